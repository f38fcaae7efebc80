# Manifest of models/saga-stereo.pt: saga-barrier's recipe (the paper's J + a barrier on the closest
# sample + a 4 m ceiling, 2 epochs of 90k bank samples from the 6-epoch models/saga.pt of 2026-12-17, in git history) with half of the training
# samples' depth passed through the stereo camera model that sensors.profile=d435 flies
# (augment.stereo_share = 0.5: disparity noise, shadows, holes, speckles; docs/training.md). Not the
# paper's method: reported in its own rows, never as "saga". Made 2026-12-22 on the second 2-core machine.
model: models/saga-stereo.pt
made_by:
  init: runs/saga-6ep.pt  # the 6-epoch models/saga.pt of 2026-12-17: git show 86ff0a6:models/saga.pt > runs/saga-6ep.pt; sha256 85f4d68ef87f10755b4dcd10e357a561878040b7a21bd300df5d905f0f067c51
  train: ./build/apps/saga/saga train --arch saga --init runs/saga-6ep.pt --out runs/saga-stereo --epochs 2 --set train.threads=1 --set cost.barrier=2 --set cost.ceiling_m=4 --set augment.stereo_share=0.5
  copy: cp runs/saga-stereo/model.pt models/saga-stereo.pt
  note: >-
    One run of the command above (as runs/aug-stereo), the map bank made first (8 min); 595 s of
    training beside evaluations. The only difference from models/saga-barrier.pt's command is
    augment.stereo_share=0.5: the ablation of the stereo augmentation is this model against that one.
    Run again with the command above on the same machine (runs/saga-stereo, 871 s beside two
    evaluations): all 49 weight tensors the same bit for bit (tests/cli/model_weights.py same), every
    loss of log.csv the same; the file differs only in the command it records (its --out).
    An earlier run of the same command on the first machine (2026-12-17, not kept) gave a held-out
    collision choice of 6.65% where this one gives 6.08%: LibTorch's CPU kernels differ between the
    machines (docs/benchmark.md, "On another machine").
training:  # epoch 2 of the run (models/saga-stereo_train_log.csv): its validation row, under the training objective (exact depth)
  seed: 0
  samples: 180000
  training_seconds: 595
  final_val: {loss: 4.8876, traj: 4.3121, score: 0.5755, top1: 0.2343, top3: 0.5395, regret: 0.2770, safe_choice: 0.9303, collision_choice: 0.0608}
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
      stereo_share: 0.5
      stereo_subpixel_px: 0.080000000000000002
      stereo_hole_probability: 0.01
    train:
      batch_size: 16
      learning_rate: 0.00014999999999999999
      weight_decay: 0.01
      grad_clip_norm: 5
      val_fraction: 0.10000000000000001
      seed: 0
      max_samples: 0
      init_from: models/saga.pt  # the 6-epoch one, then at that path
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
offline_measure:  # the bank's 20 validation maps, the paper's J (saga score --model models/saga-stereo.pt)
  top1: 0.2330
  top3: 0.5380
  mean_regret: 0.2067
  safe_choice: 0.9303
  collision_choice: 0.0608
  lowest_j_unsafe: 0.0367
evaluation:  # results/main's 50 maps a speed (seeds 1000..), flown on the second machine (as results/main-machine2)
  command: ./build/apps/saga/saga eval --planners saga-stereo,saga-stereo+check --speeds 2,3,4 --episodes 50 --seed 1000 --out results/sensing/ideal-stereo  # and --speeds 5,6 (ideal-stereo-56)
  paper_selection:
    success_rate: {2: 1.00, 3: 1.00, 4: 0.96, 5: 0.94, 6: 0.94}
    min_safety_m_successful: {2: 0.76, 3: 0.78, 4: 0.81, 5: 0.83, 6: 0.80}
    time_s_successful: {2: 53.0, 3: 35.3, 4: 26.1, 5: 21.0, 6: 17.9}
  with_check:
    success_rate: {2: 0.98, 3: 1.00, 4: 1.00, 5: 1.00, 6: 1.00}
    min_safety_m_successful: {2: 0.76, 3: 0.79, 4: 0.82, 5: 0.81, 6: 0.81}
  under_real_sensors:  # --set sensors.profile=real --set depth_filter.enabled=true --set episode.plan_from=reanchor (results/sensing/real-stereo)
    paper_selection_success_rate: {2: 0.96, 3: 0.98, 4: 1.00, 5: 0.94, 6: 0.92}
    with_check_success_rate: {2: 0.96, 3: 0.98, 4: 0.98, 5: 1.00, 6: 1.00}
    min_safety_m_successful: {2: 0.80, 3: 0.78, 4: 0.81}
  ablation:  # the same machine, maps and profile: models/saga-barrier.pt, the same recipe without the stereo share
    saga_barrier_under_real: {alone: {2: 0.92, 3: 0.88, 4: 0.88}, with_check: {2: 0.90, 3: 0.98, 4: 0.94}}  # results/sensing/real-barrier-machine2
    saga_barrier_ideal: {alone: {2: 0.94, 3: 1.00, 4: 1.00, 5: 0.90, 6: 1.00}, with_check: {2: 0.98, 3: 1.00, 4: 1.00, 5: 0.98, 6: 1.00}}  # results/main-machine2
  tables: [results/sensing/ideal-stereo/table.md, results/sensing/ideal-stereo-56/table.md, results/sensing/real-stereo/table.md, results/sensing/real-stereo-56/table.md]
