# Manifest of models/yopo.pt: the YOPO baseline trained by this project's pipeline at its
# default settings (configs/default.yaml, whose objective is the paper's plus a virtual ceiling at
# 4 m, cost.ceiling_m). It does NOT reach the paper's figures (see evaluation below and the README).
model: models/yopo.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch yopo --data data/train --out runs/yopo
  copy: cp runs/yopo/model.pt models/yopo.pt
  note: >-
    Run on this project's development machine (2 cores). Trained in two parts like models/saga.pt: 6 epochs (20 min) as the ceiling experiment, then --resume --epochs 10 (about 15 min); equal to the one-command run above.
    Training with train.threads=1 is bit-for-bit reproducible and a resumed run ends with the
    weights of an uninterrupted one (both tested); with 2 threads the floating-point reduction
    order of the thread pool can differ between runs.
architecture_and_training:
  model:
    arch: yopo
    backbone: compact
    input_height: 96
    input_width: 160
    hidden_dim: 256
    heads: 8
    modulation_hidden: 128
    yopo_feature_dim: 64
    yopo_hidden: 256
    max_depth_m: 20
    goal_scale_m: 10
    seed: 0
  lattice:
    rows: 3
    cols: 5
    yaw_span_deg: 90
    pitch_span_deg: 60
    refine_yaw_deg: 15
    refine_pitch_deg: 15
    radius_m: 5
  limits:
    max_speed_mps: 6
    max_accel_mps2: 6
  command: /tmp/saga_train_bin3 train --arch yopo --data /tmp/ds100k --out runs/yopo-ceiling4 --epochs 10 --set cost.ceiling_m=4 --resume
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 10
  batch_size: 16
  learning_rate: 0.00014999999999999999
  steps: 56250
  training_seconds: 2036.9257385649998
  threads: 2
  final_train_loss: 4.2150350999832149
  final_val:
    loss: 4.1274182491302494
    score: 0.49827546482086182
    smoothness: 294.48626437988281
    safety: 2.611708962440491
    goal: 2.9381467176437379
    acceleration: 42.768005242919926
objective:  # configs/default.yaml sections cost, augment, train (epochs 10)
  cost:                    # training objective (REFERENCE.md 1, de-normalised at 6 m/s)
    smoothness: 0.0012860082304526749   # 10 / 6^5
    acceleration: 0.0046296296296296294 # 1 / 6^3
    safety: 1.0
    goal: 0.15
    safety_d0_m: 1.2
    safety_sigma_m: 0.6
    ceiling_m: 4.0         # a virtual ceiling in the safety term at the top of the training poses
                           # (dataset.pose_z_max_m); 0 = none, the paper's objective
    safety_samples: 30
    traj: 1.0
    score: 1.0
  augment:                 # motion-state augmentation per sample (REFERENCE.md 1)
    vx_offset: 1.2
    vx_lognormal_mu: 0.6
    vx_lognormal_sigma: 2.0
    vy_sigma: 0.45
    vz_sigma: 0.3
    a_sigma_xy: 0.5
    a_sigma_z: 0.3
    limit: 1.2
    goal_length_m: 10.0
    goal_yaw_sigma_deg: 20.0
    goal_pitch_sigma_deg: 10.0
    goal_pull_probability: 0.1
  train:
    epochs: 10
    batch_size: 16
    learning_rate: 0.00015
    weight_decay: 0.01
    grad_clip_norm: 5.0
    val_fraction: 0.1
    seed: 0
    threads: 0
    checkpoint_every_steps: 500
    log_every_steps: 50
    max_samples: 0
dataset_map_seeds_note: >-
  The training maps are 60 x 60 m pillar and forest maps whose generator seeds (listed above) are
  derived by SplitMix64 from dataset seed 1; the benchmark flies pillar maps of seeds 1000-1049
  (and the density sweep the same seeds at other densities).
evaluation:
  command: ./build/apps/saga/saga eval --planners saga,saga-noppe,yopo --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/main
  protocol: DESIGN.md pillars benchmark (0.125 pillars per m^2, maps with the 10 m band of pillars around the region since commit 5abef6c), SO3 controller, planning from the reference state at 30 Hz
  arrival: every planner ends with the shared stop at the goal (configs/default.yaml section arrival)
  check: every planner chooses through the depth check (section check, not the paper's; since commit 887d002), asking to look aside when it brakes (check.look_deg, since commit 768dd1a), with the memory of the last 30 frames, turns finished and kept in one direction (check.memory_frames, episode.look_until_reached, check.keep_turning; since commit e427091)
  success_rate: {2: 0.80, 3: 0.82, 4: 0.80, 5: 0.78, 6: 0.88}
  min_safety_m_successful: {2: 0.51, 3: 0.50, 4: 0.52, 5: 0.52, 6: 0.52}
  table: results/main/table.md
  without_memory:  # --set check.memory_frames=0 --set episode.look_until_reached=false --set check.keep_turning=false (results/experiments/check_no_memory, results/main of the morning of 2026-12-13)
    success_rate: {2: 0.78, 3: 0.80, 4: 0.74, 5: 0.72, 6: 0.88}
    min_safety_m_successful: {2: 0.49, 3: 0.47, 4: 0.50, 5: 0.51, 6: 0.50}
  without_look:  # --set check.look_deg=0 and the memory, finished turns and kept direction off (results/experiments/check_no_look, results/main until the morning of 2026-12-13)
    success_rate: {2: 0.78, 3: 0.74, 4: 0.70, 5: 0.74, 6: 0.78}
    min_safety_m_successful: {2: 0.49, 3: 0.47, 4: 0.52, 5: 0.51, 6: 0.51}
  paper_selection:  # --set check.enabled=false, the same maps (results/experiments/paper_selection)
    success_rate: {2: 0.08, 3: 0.08, 4: 0.16, 5: 0.14, 6: 0.12}
    min_safety_m_successful: {2: 0.31, 3: 0.33, 4: 0.32, 5: 0.39, 6: 0.37}
  paper_clutter:  # --set pillars.density_per_m2=0.05 (results/density/density_0.05)
    success_rate: {2: 0.96, 3: 0.98, 4: 0.96}
    min_safety_m_successful: {2: 0.80, 3: 0.81, 4: 0.80}
  before_check_and_band:  # results/experiments/no_check (the results/main of 2026-12-12)
    success_rate: {2: 0.28, 3: 0.22, 4: 0.26, 5: 0.28, 6: 0.26}
    min_safety_m_successful: {2: 0.41, 3: 0.37, 4: 0.39, 5: 0.41, 6: 0.44}
  density_sweep: results/density/table.md (scripts/density_sweep.sh results/density 0.03,0.05,0.08 saga,saga-noppe,yopo 2,3,4 50; 0.125 is results/main)
