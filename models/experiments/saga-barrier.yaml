# Manifest of models/experiments/saga-barrier.pt: an EXPERIMENT, not a default. models/saga.pt's
# pipeline (same dataset, seed and 10 epochs) with this project's barrier on the closest safety
# sample added to the objective (cost.barrier=10, cost.barrier_m=0.6; saga/core/trajectory_cost.hpp),
# the objective that took every collision away from the privileged expert
# (results/experiments/objective).
model: models/experiments/saga-barrier.pt
made_by:
  dataset: ./build/apps/saga/saga dataset --maps 10 --samples-per-map 10000 --seed 1 --out data/train
  train: ./build/apps/saga/saga train --arch saga --data data/train --out runs/saga-barrier --set cost.barrier=10
  copy: cp runs/saga-barrier/model.pt models/experiments/saga-barrier.pt
  note: >-
    One uninterrupted run on this project's development machine (2 cores; the test suite ran
    beside it for about 12 minutes): 36.6 min. Its losses are not comparable with the other
    models': the barrier term is part of the trajectory loss and of the score's target.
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
  command: /tmp/saga_train_bar train --arch saga --data /tmp/ds100k --out /tmp/runs/saga-barrier --set cost.barrier=10
  dataset: /tmp/ds100k
  dataset_samples: 100000
  dataset_map_seeds: [16426749733908472274, 11307929391937519715, 18243076694608661927, 16110625466869992751, 10792541344497096107, 8397212290477484817, 1369934104214511751, 11820614438990854082, 5757919801465953415, 13420832227164671130]
  seed: 0
  epochs: 10
  batch_size: 16
  learning_rate: 0.00014999999999999999
  lr_schedule: constant
  steps: 56250
  training_seconds: 2198.199281312
  threads: 2
  final_train_loss: 9.1035656642913825
  final_val:
    loss: 8.8741431915283204
    score: 1.398136706018448
    smoothness: 809.36950380859378
    safety: 1.8938858064651489
    goal: 7.1721247299194335
    acceleration: 82.296009423828124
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
      barrier: 10
      barrier_m: 0.59999999999999998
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
  command: ./build/apps/saga/saga eval --planners saga-barrier --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/barrier/d0.125
  arrival: every planner ends with the shared stop at the goal (configs/default.yaml section arrival, the default since commit 5733966)
  success_rate: {2: 0.02, 3: 0.02, 4: 0.02, 5: 0.04, 6: 0.14}
  min_safety_m_successful: {2: 0.63, 3: 0.68, 4: 0.70, 5: 0.53, 6: 0.51}
  outcomes: mostly timeouts (20-33 of 50 per speed) and leaving the flight region (9-16); collisions 7-12 (models/saga.pt 32-39)
  table: results/experiments/barrier/d0.125/table.md
  compare: models/saga.pt 0.32/0.22/0.26/0.36/0.34 on the same maps (results/experiments/no_check, called results/main then; no depth check, no band of pillars)
evaluation_density_0_05:
  command: ./build/apps/saga/saga eval --planners saga-barrier --models-dir models/experiments --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.05 --out results/experiments/barrier/d0.05
  success_rate: {2: 0.62, 3: 0.62, 4: 0.60}
  min_safety_m_successful: {2: 0.69, 3: 0.72, 4: 0.73}
  outcomes: 0-2 collisions, 14-18 flights leave the region, 2-5 time out
evaluation_oracle_ranked:
  command: ./build/apps/saga/saga eval --planners saga-barrier+oracle --models-dir models/experiments --speeds 2,4 --episodes 20 --seed 1000 --set cost.barrier=10 --out results/experiments/barrier/oracle_d0.125
  success_rate: {2: 0.00, 4: 0.00}
  outcomes: all but one time out; its own 15 candidates, ranked by the true cost, make no progress
