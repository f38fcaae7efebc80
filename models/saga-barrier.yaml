# Manifest of models/saga-barrier.pt: SAGA (the paper's network) trained with this project's objective,
# not the paper's: the paper's cost J plus a barrier on the closest sample (cost.barrier = 2, d_b = 0.6 m)
# and a virtual ceiling at 4 m (cost.ceiling_m = 4), fine-tuned 2 epochs of 90k bank samples from
# the 6-epoch models/saga.pt of 2026-12-17 (the paper's objective, bank, 6 epochs; replaced by the 50-epoch one, in git history). Reported in its own rows, never as "saga".
model: models/saga-barrier.pt
made_by:
  init: runs/saga-6ep.pt  # the 6-epoch models/saga.pt of 2026-12-17: git show 86ff0a6:models/saga.pt > runs/saga-6ep.pt; sha256 85f4d68ef87f10755b4dcd10e357a561878040b7a21bd300df5d905f0f067c51 (commit dfa5c39)
  train: ./build/apps/saga/saga train --arch saga --init runs/saga-6ep.pt --out runs/saga-barrier --epochs 2 --set train.threads=1 --set cost.barrier=2 --set cost.ceiling_m=4
  copy: cp runs/saga-barrier/model.pt models/saga-barrier.pt
  note: >-
    Made as epoch 2 of a 3-epoch run (runs/ft-barrier-ceiling, --epochs 3 --set train.keep_epoch_models=true,
    1,625 s for the 3 epochs on the 2-core machine beside an evaluation): the learning rate is constant, so
    --epochs 2 makes the same model. The checkpoint was chosen by its flights on the ablation maps
    (seeds 31337000-31337049, 48 and 48 of 50 at 2 and 4 m/s; epoch 3 flew 40 and 44), not on
    results/main's maps, which it is reported on below.
training:  # epoch 2 of the run (models/saga-barrier_train_log.csv): its validation row, under the training objective
  seed: 0
  samples: 180000
  training_seconds: 1118
  final_val: {loss: 4.8112, traj: 4.2963, score: 0.5149, top1: 0.2285, top3: 0.5525, regret: 0.2861, safe_choice: 0.9254, collision_choice: 0.0648}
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
  objective:
    cost:
      smoothness: 0.0012860082304526749
      acceleration: 0.0046296296296296294
      safety: 1
      goal: 0.14999999999999999
      goal_lateral: 0.5
      safety_d0_m: 1.2
      safety_sigma_m: 0.59999999999999998
      ceiling_m: 4
      safety_samples: 30
      barrier: 2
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
      goal_pull_min_m: 0
    train:
      batch_size: 16
      learning_rate: 0.00014999999999999999
      weight_decay: 0.01
      grad_clip_norm: 5
      val_fraction: 0.10000000000000001
      seed: 0
      max_samples: 0
      init_from: runs/bin2/saga-init.pt
    data:
      train_maps: 200
      samples_per_map: 2250
      val_maps: 20
      maps_per_epoch: 40
      maps_resident: 8
      samples_per_epoch: 90000
      val_samples_per_map: 200
      val_seed: 1000003
      pillar_density: [0.040000000000000001, 0.125]
      forest_density: [0.040000000000000001, 0.12]
      forest_fraction: 0.5
      map_size_m: [60, 60, 6]
      pose_margin_m: 10
      pose_z_m: [0.5, 4]
      min_clearance_m: 0.5
      attitude_sigma_deg: 10
      esdf_resolution_m: 0.20000000000000001
      esdf_above_m: 6
      camera: [160, 96, 90, 20, 0]
offline_measure:  # the bank's 20 validation maps, the paper's J (saga score --model models/saga-barrier.pt)
  top1: 0.2320
  top3: 0.5350
  mean_regret: 0.2030
  safe_choice: 0.9254
  collision_choice: 0.0648
  lowest_j_unsafe: 0.0420
evaluation:
  command: ./build/apps/saga/saga eval --planners saga-barrier,saga-barrier+check --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out runs/main-barrier  # then merged into results/main
  paper_selection:
    success_rate: {2: 0.98, 3: 1.00, 4: 0.98, 5: 0.94, 6: 0.96}
    min_safety_m_successful: {2: 0.77, 3: 0.78, 4: 0.80, 5: 0.80, 6: 0.80}
    time_s_successful: {2: 52.8, 3: 35.8, 4: 27.1, 5: 21.8, 6: 18.5}
  with_check:
    success_rate: {2: 1.00, 3: 0.98, 4: 1.00, 5: 1.00, 6: 1.00}
    min_safety_m_successful: {2: 0.80, 3: 0.81, 4: 0.82, 5: 0.80, 6: 0.82}
  ablation_maps:  # seeds 31337000-31337049, alone
    success_rate: {2: 0.96, 4: 0.96}
    min_safety_m_successful: {2: 0.79, 4: 0.80}
  table: results/main/table.md
  dense:  # --set pillars.density_per_m2=0.125, results/dense
    paper_selection_success_rate: {2: 0.48, 3: 0.58, 4: 0.50}
    with_check_success_rate: {2: 0.60, 3: 0.76, 4: 0.80}
    table: results/dense/table.md
