# Manifest of models/saga-noppe.pt: SAGA w/o PPE (the ablation), trained 2026-12-16 by this project's pipeline at its
# default settings (configs/default.yaml: YOPO's objective with the lateral goal term, no ceiling,
# YOPO's pose region and goal lengths), compact backbone, 6 epochs (the paper: 50).
model: models/saga-noppe.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch saga-noppe --data data/train --out runs/saga-noppe --epochs 6 --set train.threads=1
  copy: cp runs/saga-noppe/model.pt models/saga-noppe.pt && cp runs/saga-noppe/log.csv models/saga-noppe_train_log.csv
  note: >-
    Run on this project's development machine (2 cores), the three models side by side with one
    thread each (train.threads=1, so the run is bit-for-bit reproducible), 36-44 min; the dataset
    took 97 s. The run's own paths (/work/...) are rewritten to the README's below.
architecture_and_training:
  model:
    arch: saga-noppe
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
  command: ./build/apps/saga/saga train --arch saga-noppe --data data/train --out runs/saga-noppe --epochs 6 --set train.threads=1
  dataset: data/train
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 6
  batch_size: 16
  learning_rate: 0.00014999999999999999
  lr_schedule: constant
  steps: 33750
  training_seconds: 2620.5635431780001
  threads: 1
  final_train_loss: 3.3088667249679564
  final_val:
    loss: 3.3446950061798097
    score: 0.19689476208686829
    smoothness: 234.04142382812501
    safety: 2.0367345369338992
    goal: 2.9092058967590333
    acceleration: 37.909662762451177
    top1: 0.1757
    top3: 0.45300000000000001
    regret: 0.29608719024658203
  objective:
    cost:
      smoothness: 0.0012860082304526749
      acceleration: 0.0046296296296296294
      safety: 1
      goal: 0.14999999999999999
      goal_lateral: 0.5
      safety_d0_m: 1.2
      safety_sigma_m: 0.59999999999999998
      ceiling_m: 0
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
      goal_pull_min_m: 0
    train:
      batch_size: 16
      learning_rate: 0.00014999999999999999
      weight_decay: 0.01
      grad_clip_norm: 5
      val_fraction: 0.10000000000000001
      seed: 0
      max_samples: 0
offline_measure:  # the validation split (10,000 samples); saga score --model models/saga-noppe.pt --data data/train
  top1: 0.1757
  top3: 0.4530
  mean_regret: 0.2961
  note: final_val's top1/top3/regret above (tests/train/test_trainer.cpp checks that saga score gives the same)
evaluation:
  command: ./build/apps/saga/saga eval --planners saga,saga-noppe,yopo,saga+check,saga-noppe+check,yopo+check --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/main
  protocol: DESIGN.md pillars benchmark at 0.0625 pillars per m^2 with the 10 m band, SO3 controller, YOPO's yaw policy, planning from the reference state at 30 Hz, the shared arrival stop; Avg./Min. Safety without the ground
  paper_selection:  # saga-noppe: the lowest predicted score as it is
    success_rate: {2: 0.56, 3: 0.66, 4: 0.58, 5: 0.68, 6: 0.66}
    avg_safety_m_successful: {2: 2.28, 3: 2.26, 4: 2.29, 5: 2.29, 6: 2.27}
    min_safety_m_successful: {2: 0.70, 3: 0.65, 4: 0.72, 5: 0.62, 6: 0.71}
  with_check:  # saga-noppe+check
    success_rate: {2: 0.94, 3: 0.96, 4: 0.98, 5: 0.96, 6: 0.98}
    min_safety_m_successful: {2: 0.72, 3: 0.71, 4: 0.74, 5: 0.75, 6: 0.76}
  table: results/main/table.md
  dense:  # --set pillars.density_per_m2=0.125, results/dense
    paper_selection_success_rate: {2: 0.26, 3: 0.30, 4: 0.30, 5: 0.32, 6: 0.38}
    with_check_success_rate: {2: 0.58, 3: 0.62, 4: 0.68, 5: 0.70, 6: 0.66}
    table: results/dense/table.md
