# Manifest of models/experiments/saga-20ep.pt: an EXPERIMENT, not a default. models/saga.pt
# trained on for 10 more epochs (20 in all), everything else the default pipeline: does more
# training help? (YOPO's reference trains 50 epochs.)
model: models/experiments/saga-20ep.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch saga --data data/train --out runs/saga-20ep --epochs 20
  copy: cp runs/saga-20ep/model.pt models/experiments/saga-20ep.pt
  note: >-
    Run on this project's development machine (2 cores) by resuming a copy of models/saga.pt's
    run folder (its checkpoint after epoch 10) with --resume --epochs 20; constant learning rate
    and epoch-seeded shuffles make that the same as the one 20-epoch command above.
architecture_and_training:
  model:
    arch: saga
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
  command: /tmp/saga_train_bin4 train --arch saga --data /tmp/ds100k --out runs/saga-20ep --epochs 20 --resume
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 20
  batch_size: 16
  learning_rate: 0.00014999999999999999
  steps: 112500
  training_seconds: 5247.9734229269998
  threads: 2
  final_train_loss: 3.5526187562942506
  final_val:
    loss: 3.5186434383392338
    score: 0.15354286034107209
    smoothness: 319.37385749511719
    safety: 2.3407572595596315
    goal: 2.6461986431121827
    acceleration: 46.806354025268554
  objective:
    cost:
      smoothness: 0.0012860082304526749
      acceleration: 0.0046296296296296294
      safety: 1
      goal: 0.14999999999999999
      safety_d0_m: 1.2
      safety_sigma_m: 0.59999999999999998
      ceiling_m: 4
      safety_samples: 30
      traj: 1
      score: 1
    augment:
      vx_offset: 1.2
      vx_lognormal_mu: 0.59999999999999998
      vx_lognormal_sigma: 2
      vy_sigma: 0.45000000000000001
      vz_sigma: 0.29999999999999999
      a_sigma_xy: 0.5
      a_sigma_z: 0.29999999999999999
      limit: 1.2
      goal_length_m: 10
      goal_yaw_sigma_deg: 20
      goal_pitch_sigma_deg: 10
      goal_pull_probability: 0.10000000000000001
    train:
      batch_size: 16
      learning_rate: 0.00014999999999999999
      weight_decay: 0.01
      grad_clip_norm: 5
      val_fraction: 0.10000000000000001
      seed: 0
      max_samples: 0
evaluation:
  command: ./build/apps/saga/saga eval --planners saga-20ep,saga-noppe-20ep,yopo-20ep --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/all_20ep
  arrival: every planner ends with the shared stop at the goal (configs/default.yaml section arrival, the default since commit 5733966)
  success_rate: {2: 0.50, 3: 0.34, 4: 0.32, 5: 0.36, 6: 0.38}
  min_safety_m_successful: {2: 0.42, 3: 0.47, 4: 0.46, 5: 0.48, 6: 0.41}
  table: results/experiments/all_20ep/table.md
  compare: models/saga.pt (10 epochs) 0.32/0.22/0.26/0.36/0.34 on the same maps (results/experiments/no_check, called results/main then; no depth check, no band of pillars)
evaluation_density_0_05:  # about the paper's clutter (README "Why the planners fail")
  command: ./build/apps/saga/saga eval --planners saga-20ep,saga-noppe-20ep,yopo-20ep --models-dir models/experiments --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.05 --out results/experiments/all_20ep_d0.05
  success_rate: {2: 1.00, 3: 0.98, 4: 0.98}
  min_safety_m_successful: {2: 0.79, 3: 0.82, 4: 0.79}
  table: results/experiments/all_20ep_d0.05/table.md
evaluation_with_check:  # the default benchmark of commits 887d002 (depth check) and 5abef6c (band of pillars), before check.look_deg (768dd1a): add --set check.look_deg=0
  command: ./build/apps/saga/saga eval --planners saga-20ep,saga-noppe-20ep,yopo-20ep --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/check_20ep
  success_rate: {2: 0.80, 3: 0.76, 4: 0.86, 5: 0.76, 6: 0.78}
  min_safety_m_successful: {2: 0.51, 3: 0.52, 4: 0.52, 5: 0.53, 6: 0.52}
  table: results/experiments/check_20ep/table.md
evaluation_with_look:  # today's default benchmark (the depth check looks aside when it brakes, commit 768dd1a)
  command: ./build/apps/saga/saga eval --planners saga-20ep,saga-noppe-20ep,yopo-20ep --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/look_20ep
  success_rate: {2: 0.80, 3: 0.82, 4: 0.92, 5: 0.88, 6: 0.90}
  min_safety_m_successful: {2: 0.51, 3: 0.51, 4: 0.52, 5: 0.50, 6: 0.51}
  table: results/experiments/look_20ep/table.md
