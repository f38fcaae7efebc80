# Manifest of models/experiments/saga-cosine.pt: an EXPERIMENT, not a default. models/saga.pt's
# pipeline (same dataset, objective, seed and 10 epochs) with a cosine learning-rate schedule
# (train.lr_schedule=cosine: 1.5e-4 down to 0 over the 10 epochs) instead of a constant one.
model: models/experiments/saga-cosine.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch saga --data data/train --out runs/saga-cosine --set train.lr_schedule=cosine
  copy: cp runs/saga-cosine/model.pt models/experiments/saga-cosine.pt
  note: >-
    One uninterrupted run on this project's development machine (2 cores, nothing else running
    for most of it): 36 min.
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
  command: /tmp/saga_bin7 train --arch saga --data /tmp/ds100k --out runs/saga-cosine --set train.lr_schedule=cosine
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 10
  batch_size: 16
  learning_rate: 0.00014999999999999999
  lr_schedule: cosine
  steps: 56250
  training_seconds: 2185.2944390940002
  threads: 2
  final_train_loss: 3.6531523561477659
  final_val:
    loss: 3.5867759147644045
    score: 0.17682227907180786
    smoothness: 308.2739911376953
    safety: 2.3962659585952761
    goal: 2.7198812667846681
    acceleration: 45.200712051391605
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
      lr_schedule: cosine
      lr_schedule_epochs: 10
      weight_decay: 0.01
      grad_clip_norm: 5
      val_fraction: 0.10000000000000001
      seed: 0
      max_samples: 0
evaluation:
  command: ./build/apps/saga/saga eval --planners saga-cosine --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/cosine
  arrival: every planner ends with the shared stop at the goal (configs/default.yaml section arrival, the default since commit 5733966)
  success_rate: {2: 0.34, 3: 0.30, 4: 0.32, 5: 0.32, 6: 0.24}
  min_safety_m_successful: {2: 0.42, 3: 0.43, 4: 0.42, 5: 0.42, 6: 0.51}
  table: results/experiments/cosine/table.md
  compare: models/saga.pt (constant rate) 0.32/0.22/0.26/0.36/0.34, min safety 0.36/0.42/0.41/0.41/0.39, on the same maps (results/experiments/no_check, called results/main then; no depth check, no band of pillars); final validation loss 3.587 against 3.593
