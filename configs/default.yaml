# saga defaults. Every value here equals the built-in default of the struct that reads it
# (tests/core/test_config.cpp checks this); copy the file, change what you need, and pass it
# with --config FILE, or override one value with --set section.key=value.

lattice:                 # anchor lattice (paper: Anchor-based Planning Space; YOPO)
  rows: 3                # pitch levels: +20, 0, -20 deg
  cols: 5                # yaw levels: +36, +18, 0, -18, -36 deg
  yaw_span_deg: 90.0     # spacing = span / cols
  pitch_span_deg: 60.0   # spacing = span / rows
  refine_yaw_deg: 15.0   # +- range of the yaw refinement
  refine_pitch_deg: 15.0
  radius_m: 5.0          # R: r in [0, 2R]

limits:                  # decoding scale at the training speed
  max_speed_mps: 6.0
  max_accel_mps2: 6.0

camera:
  width: 160
  height: 96
  hfov_deg: 90.0         # fx = fy = 80 px at 160 px width
  max_range_m: 20.0
  pitch_deg: 0.0         # extrinsic pitch on the body, nose-up positive
  offset_body: [0.0, 0.0, 0.0]
  noise:
    enabled: false
    sigma_base_m: 0.005
    sigma_per_m2: 0.001
    dropout_probability: 0.01
  stereo:                # an active stereo pair's errors (RealSense D435-like; saga/world/stereo_depth.hpp)
    enabled: false
    baseline_m: 0.05     # the second imager to the right
    subpixel_px: 0.08    # disparity error: sigma_z = z^2 s / (fx B), 80 mm at 2 m
    min_range_m: 0.2
    cutoff_m: 10.0
    dropout_start_m: 4.0 # holes grow linearly from here ...
    dropout_full_m: 8.0  # ... to dropout_probability here, kept to the cutoff
    dropout_probability: 0.2
    grazing_limit_deg: 75.0
    hole_probability: 0.01
    false_near_probability: 0.003
    quantum_m: 0.001     # the depth unit
    shadow: true         # the band beside near edges one imager sees

pillars:                 # the benchmark protocol of docs/benchmark.md
  x_min: -40.0
  x_max: 40.0
  y_min: -20.0
  y_max: 20.0
  z_max: 6.0
  density_per_m2: 0.0625 # 200 pillars in 80 x 40 m: one per 4 x 4 m, as YOPO's world (dense protocol: 0.125)
  diameter_min: 0.25
  diameter_max: 1.05
  height_min: 7.0
  height_max: 9.0
  min_center_spacing: 1.2
  keep_out: 2.0          # free space around start and goal, to the pillar surface
  start_x: -35.0
  goal_x: 35.0
  start_goal_y_range: 15.0
  flight_z: 1.5
  surround_m: 10.0       # pillars also fill a band this wide around the region (after the region's own)
  max_attempts_per_pillar: 200

forest:
  x_min: -40.0
  x_max: 40.0
  y_min: -20.0
  y_max: 20.0
  z_max: 6.0
  density_per_m2: 0.08
  radius_min: 0.1
  radius_max: 0.45
  height_min: 7.0
  height_max: 12.0
  max_tilt_deg: 15.0
  min_center_spacing: 1.5
  keep_out: 2.0
  start_x: -35.0
  goal_x: 35.0
  start_goal_y_range: 15.0
  flight_z: 1.5
  max_attempts_per_tree: 200

rings:                   # pillars + vertical elliptical rings
  ring_density_per_m2: 0.01
  semi_axis_min: 0.6
  semi_axis_max: 1.6
  tube_radius: 0.1
  center_z_min: 1.5
  center_z_max: 3.0
  pillars: {}            # same keys as the pillars section; empty = the pillar defaults

walls:
  x_min: -40.0
  x_max: 40.0
  y_min: -20.0
  y_max: 20.0
  z_max: 6.0
  count: 40
  length_min: 2.0
  length_max: 8.0
  thickness: 0.3
  height_min: 3.0
  height_max: 8.0
  min_spacing: 2.5
  keep_out: 2.0
  start_x: -35.0
  goal_x: 35.0
  start_goal_y_range: 15.0
  flight_z: 1.5
  max_attempts_per_wall: 400

esdf:
  resolution_m: 0.1
  margin_m: 1.0
  z_margin_m: 0.5
  threads: 0             # 0 = all cores

model:                   # the planner network (stored inside every model file)
  arch: saga             # saga | saga-noppe | yopo
  backbone: compact      # compact | resnet14 | resnet18
  input_height: 96
  input_width: 160
  hidden_dim: 256        # C_h
  heads: 8
  modulation_hidden: 128
  yopo_feature_dim: 64
  yopo_hidden: 256
  max_depth_m: 20.0      # depth / max_depth, no return -> 1 (the dataset's camera range wins)
  goal_scale_m: 10.0     # g / max(|g|, goal_scale)
  seed: 0

cost:                    # training objective (YOPO's, de-normalised at 6 m/s)
  smoothness: 0.0012860082304526749   # 10 / 6^5
  acceleration: 0.0046296296296296294 # 1 / 6^3
  safety: 1.0
  goal: 0.15             # w_g (SmoothL1(|g|, p_T . g_hat) + goal_lateral * |p_T off the goal line|)
  goal_lateral: 0.5      # YOPO's lateral part (Euclidean norm, vertical included); 0 = none
  safety_d0_m: 1.2
  safety_sigma_m: 0.6
  ceiling_m: 0.0         # > 0: a virtual ceiling at this height in the safety term; 0 = none, YOPO's
                         # (the ESDF extends dataset.esdf_above_m above the map); experiments used 4
  safety_samples: 30
  barrier: 0.0           # w_b: this project's barrier on the closest sample (0 = none, the paper's)
  barrier_m: 0.6         # d_b: it charges (max(0, d_b - d_min) / d_b)^2
  traj: 1.0
  score: 1.0             # SmoothL1(score, J): the paper's score loss
  score_ranking: 0.0     # not the paper's: + w times a listwise cross-entropy of softmax(-J/tau) and softmax(-score/tau)
  ranking_temperature: 0.1  # tau
  score_objective: regression  # the paper's; collision_first: YOPO's later top-1 cross-entropy toward the best
                         # collision-free candidate; both: the two summed (saga/core/trajectory_cost.hpp)
  score_collision_m: 0.25  # collision_first / both: a candidate this close to an obstacle is colliding

augment:                 # motion-state augmentation per sample (YOPO's)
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
  goal_pull_min_m: 0.0   # with that probability the goal length is U(goal_pull_min_m, goal_length_m)
  stereo_share: 0.0      # not the paper's: this share of training samples sees its depth through camera.stereo's model

dataset:                 # saga dataset (--maps, --samples-per-map, --seed override these)
  maps: 10
  samples_per_map: 10000
  seed: 1
  map_size_x_m: 60.0
  map_size_y_m: 60.0
  z_max_m: 6.0
  pillar_density_min: 0.06
  pillar_density_max: 0.2
  forest_density_min: 0.04
  forest_density_max: 0.12
  forest_fraction: 0.5
  pose_margin_m: 10.0    # poses at least this far inside the map: the central 40 x 40 m, as YOPO
  pose_z_min_m: 0.5
  pose_z_max_m: 4.0
  min_clearance_m: 0.5
  attitude_sigma_deg: 10.0
  esdf_resolution_m: 0.2
  esdf_above_m: 6.0      # the ESDF reaches this far above the map (YOPO: 6 m), lookups clamped to it
  png_compression: 3
  threads: 0

bank:                    # saga train without --data: maps drawn and rendered while training runs
  train_maps: 200         # training maps, seeded from train.seed
  val_maps: 20            # held-out maps (bank.val_seed; no training map shares a seed)
  maps_per_epoch: 40      # an epoch visits these many of the training maps, walking the bank
  maps_resident: 8        # batches mix the samples of this many maps (their ESDFs in memory, the next group built beside)
  samples_per_epoch: 90000
  val_samples_per_map: 200
  val_seed: 1000003
  pillar_density_min: 0.04   # the benchmark's range
  pillar_density_max: 0.125
  forest_density_min: 0.04
  forest_density_max: 0.12
  forest_fraction: 0.5

train:
  epochs: 10
  batch_size: 16
  learning_rate: 0.00015
  lr_schedule: constant   # or cosine: decays to 0 over the epochs (then --resume cannot lengthen a run)
  weight_decay: 0.01
  grad_clip_norm: 5.0
  val_fraction: 0.1
  seed: 0
  threads: 0             # LibTorch threads; 0 = every core (the batch loader runs beside them at a lower priority)
  checkpoint_every_steps: 500
  log_every_steps: 50
  max_samples: 0
  init_from: ""           # a model file to start from (fine-tuning; saga train --init); "" = seeded initialisation
  fused: true            # the ESDF lookup and clipping + AdamW in one loop each; false: LibTorch ops (the shipped models bit for bit)
  fused_norm: true       # each batch norm + ReLU of the backbone as one function; false: LibTorch's (runs before 2026-12-25's fifth session)
  blocked_layout: false  # fp32 only: the backbone on oneDNN's blocked layout through forward and backward (level with fused_norm here)
  keep_epoch_models: false  # also RUN/epoch-NNN.pt after each epoch (to fly every checkpoint of a run)
  sync_batch_norm: true  # data-parallel runs: batch-norm statistics over all ranks (one process's weights); false: each rank's own
  depth_store: true      # read depth from a raw store made once beside the samples (2 bytes a pixel) rather than decoding PNGs a step
  precision: fp32        # or bf16: forward and backward on a bfloat16 copy (CPUs with AVX512_BF16 or AMX only), weights and optimiser fp32

closed_loop:             # closed-loop states in training (DAgger, the cost as teacher; saga/train/closed_loop.hpp)
  share: 0.0             # of each batch drawn from states the network flew into; 0 = off (the paper's)
  first_epoch: 1         # the first round of flights before this epoch (0-based)
  every_epochs: 1        # then one every this many epochs
  maps: 8                # bank training maps flown a round (seeded draw), each at every speed
  speeds: [2.0, 3.0, 4.0]
  keep_every: 3          # every n-th plan of a flight is kept (30 Hz camera -> 10 Hz)
  rounds_kept: 2         # batches draw from the last this-many rounds
  threads: 0             # flights in parallel; 0 = all cores

episode:                 # closed-loop flight (docs/benchmark.md)
  max_speed_mps: 4.0
  camera_rate_hz: 30.0   # a plan per depth frame
  control_rate_hz: 50.0
  ideal_tracking: false
  plan_from: reference    # where a plan starts: reference | odometry | reanchor (saga/plan/flight/pilot.hpp)
  reanchor_position_m: 0.5   # reanchor: the odometry once it is this far from the reference
  reanchor_velocity_mps: 1.0 # ... or its velocity this far from the reference's
  goal_radius_m: 1.5
  collision_distance_m: 0.25
  timeout_factor: 3.0    # timeout = 3 x nominal time + 10 s
  timeout_extra_s: 10.0
  map_margin_m: 5.0      # leaving the region by more than this ends the flight (inside the pillars' surround)
  yaw_rate_limit_rps: 1.5707963267948966
  yaw_policy: yopo       # yopo: along v_hat + (6 |dpsi| / pi) g_hat; blend: (1 - w) v_hat + w g_hat
  goal_yaw_weight: 0.5   # the blend's w
  max_yaw_from_velocity_deg: 180.0  # the yaw stays this close to the velocity's direction (180 = no limit)
  look_until_reached: true   # a look the planner asked for is finished (true) or dropped when a plan asks none
  gust_at_s: -1.0        # a push: at this time (< 0: none) the vehicle's velocity changes by
  gust_velocity_mps: [0.0, 0.0, 0.0]  # this (world frame), as a gust or a knock would
  depth_noise: false     # the camera section's noise model on every frame
  noise_seed: 0

sensors:                 # what the planner senses; the truth flies and is scored (saga/sim/sensors.hpp,
                         # docs/benchmark.md "Sensors", parameters and sources in docs/reference.md)
  profile: ideal         # ideal (the paper's) | d435 (depth) | vio (odometry) | latency | real (all three)
  depth: profile         # each part alone: profile (as the profile says) | on | off
  odometry: profile
  latency: profile
  vio:                   # the odometry: its rate always; its errors where the odometry part is on
    rate_hz: 100.0
    position_sigma_m: 0.01
    velocity_sigma_mps: 0.03
    position_bias_walk_m: 0.03    # drift: about 0.15 m after 25 s of flight
    velocity_bias_walk_mps: 0.01  # about 0.05 m/s after 25 s
    delay_s: 0.01
    feeds_controller: true        # the SO3 controller flies on the estimate, as a vehicle's does
  latency_model:         # the latency part: a frame reaches the planner max(min, N(mean, sigma)) + transfer
    exposure_to_plan_s: 0.018     # after its exposure (about 22 ms in all), later still in spikes,
    exposure_sigma_s: 0.003       # or never (dropped); each plan's commands reach the vehicle late
    exposure_min_s: 0.010
    transfer_s: 0.004
    spike_probability: 0.005
    spike_min_s: 0.020
    spike_max_s: 0.060
    drop_probability: 0.005
    command_delay_s: 0.020        # one control period at 50 Hz

arrival:                 # the terminal phase of every planner (saga/plan/safety/arrival_planner.hpp): a stop
  enabled: true          # at the goal once it is this close and the depth image shows the way clear
  radius_m: 7.5          # Ego-planner's local-target distance
  clearance_m: 0.5       # from every surface point the frame sees
  blind_radius_m: 1.0    # path samples this close to the vehicle need not be in view
  duration_step_s: 0.05  # the shortest feasible duration on this grid, at the flight's limits
  max_duration_s: 20.0

depth_filter:            # not the paper's: a speckle filter on every frame before any planner (saga/plan/safety/depth_filter.hpp)
  enabled: false         # a return is kept with at least min_support of its 8 neighbours on its surface
  min_support: 2
  tolerance: 0.3         # |z_n - z| <= tolerance z
  median_radius: 2       # then each return the median of its surface in a (2r + 1)^2 window (px); 0 = none

check:                   # not the paper's: choose the best-scored candidate the depth frame shows clear
  enabled: false         # (saga/plan/safety/depth_check.hpp); false: the paper's argmin. saga eval NAME+check and
                         # saga demo --check fly through it whatever this says
  clearance_m: 0.5       # from every surface point the frame sees, along the whole candidate
  blind_radius_m: 1.0    # path samples this close to the vehicle need not be in view
  brake: true            # none clear: brake straight ahead (false: the best score stands)
  escape_m: 2.0          # before braking, try stops this far beyond the brake's, aside (0 = none)
  reach_m: 0.0           # > 0: a candidate need only be clear this far beyond the brake's stop (0 = all of it)
  look_deg: 60.0         # braking: ask to turn this far towards the frame's more open half (0 = never)
  memory_frames: 30      # a path's first blind_radius_m keeps clear of what the last 30 frames saw (0 = exempt)
  keep_turning: true     # braking again and again: keep turning the first brake's way (false: each frame's open side)
  keep_previous: false   # true: no candidate clear, fly on along the last path chosen while it is clear (measured: no better)

guide:                   # not the paper's: NAME+guide steers the planner along a route over the map it fuses
                         # (saga/plan/guide/guided_planner.hpp, docs/guidance.md); the map is section map's
  resolution_m: 0.2      # the route's 2D grid, projected from the map over the flight height's band
  band_below_m: 0.6      # the band: this far below the flight height...
  band_above_m: 0.6      # ...to this far above
  unknown_cost: 0.5      # extra cost per metre through space the camera has not seen (0 = free)
  hard_clearance_m: 0.5  # nearer than this to an obstacle: the full clearance cost
  soft_clearance_m: 1.0  # from here out none
  clearance_cost: 4.0    # the full clearance cost per metre
  blocked_cost: 20.0     # nearer than the vehicle's radius (map.inflation_m): this much more per metre
  avoid_radius_m: 1.5    # a stall's place is avoided this far around it
  avoid_cost: 10.0       # at this cost per metre
  switch_cost: 0.5       # off the route flown so far: this much more per metre (two near-equal ways do not take turns)
  fence: []              # [x_min, y_min, x_max, y_max] (m, world): the route keeps inside (a geofence); [] = none
  fence_inset_m: -1.0    # with fence [], a flight that has a region to keep to (saga eval, demo, Python) fences the route this far inside it (< 0: not)
  max_expansions: 200000 # search cells expanded before giving up (then the planner gets the goal itself)
  pixel_stride: 4        # the guide's map fuses every 4th pixel of every 4th row (0 = map.pixel_stride)
  map_height_m: 0.0      # and its box this tall about the vehicle (0 = map.size_m's)
  fuse_every_frames: 1   # and every frame (2: every second one, half its fusion time)
  fuse_beside: true      # the frame fused on a thread of its own while the network plans (the route searched on the frames before); false: before it
  lookahead_m: 4.0       # the carrot the planner steers to: this far along the route
  sight_clearance_m: 0.0 # ...or nearer: the farthest point the straight line reaches this clear of obstacles (0: off)
  sight_min_m: 1.0       # ...but not nearer than this along the route
  goal_distance_m: 10.0  # the planner gets the carrot's direction at this distance (its training goals':
                         # a lattice network slows down for a nearer goal), or the route's rest when shorter
  search_interval_s: 0.2 # a new route this often (5 Hz)
  search_every_frames: 6 # frames without a clock: a new route every this many
  steer_yaw: true        # the heading faces the carrot (false: the goal)
  escape: true           # detect stalls and escape them (brake, turn towards the carrot, avoid the place)
  stall_s: 5.0           # no progress for this long is a stall
  stall_progress_m: 1.0  # progress: the route this much shorter, or the vehicle this far moved
  reroute_m: 2.0         # a route this much longer than the best so far restarts the clock
  escape_speed_mps: 0.3  # the escape ends once slower than this...
  escape_heading_deg: 25 # ...and facing the carrot within this
  escape_max_s: 3.0      # or after this long
  escape_follow_m: 0.0   # then follow the route itself this far (0: no following)...
  escape_follow_speed_mps: 1.0 # ...arriving along it at this speed...
  escape_follow_max_s: 6.0     # ...for at most this long...
  escape_clearance_m: 0.4      # ...where every sample keeps this clear of the map's obstacles

quadrotor:               # the so3 quadrotor simulator of Fast-planner's and Ego-planner's repositories
  mass_kg: 0.98
  inertia: [0.00264, 0.00264, 0.00496]
  arm_m: 0.26
  motor_time_constant_s: 0.03333333333333333
  drag_coefficient: 0.021237166338267002   # 0.1 pi 0.26^2
  max_thrust_n: 38.4552
  max_torque_nm: 0.5
  integration_dt_s: 0.001

controller:              # SO3 controller gains (that simulator's)
  kx: [5.7, 5.7, 6.2]
  kv: [3.4, 3.4, 4.0]
  kR: [1.0, 1.0, 1.0]
  kOm: [0.07, 0.07, 0.1]

map:                     # the classical planners' local map (saga/mapping/occupancy_map.hpp; Ego-planner's grid map)
  resolution_m: 0.1
  size_m: [20, 20, 5]    # a box around the vehicle, a ring buffer
  p_hit: 0.65
  p_miss: 0.35
  p_min: 0.12
  p_max: 0.90
  p_occupied: 0.80
  max_ray_m: 4.5
  depth_min_m: 0.2
  depth_max_m: 5.0
  pixel_stride: 2        # Ego-planner's skip_pixel
  inflation_m: 0.25      # the vehicle radius (episode.collision_distance_m): 3 voxels

ego:                     # Ego-planner (saga/plan/classical/ego_planner.hpp); max_vel_mps = the tested speed
  control_spacing_m: 0.4
  max_vel_mps: 2.0
  max_acc_mps2: 3.0
  local_target_m: 7.5
  lambda_smooth: 1.0
  lambda_collision: 0.5
  lambda_feasibility: 0.1
  clearance_m: 0.5
  lbfgs_memory: 16
  lbfgs_iterations: 200
  max_rebounds: 20
  replan_distance_m: 1.5
  no_replan_goal_m: 2.0
  check_fraction: 0.6666666666666666
  emergency_s: 1.0
  search_max_expansions: 200000
  search_time_limit_s: 0.2

fast:                    # Fast-planner (saga/plan/classical/fast_planner.hpp); max_vel_mps = the tested speed
  max_vel_mps: 3.0
  max_acc_mps2: 2.0
  control_spacing_m: 0.4
  lambda_smooth: 10.0
  lambda_dist: 5.0
  lambda_feas: 0.00001
  lambda_end: 0.01
  dist0_m: 0.4
  max_evaluations: 300
  max_time_s: 0.0        # Fast-planner's 5 ms optimisation cap is off: a wall-clock limit makes flights machine-dependent
  realloc_passes: 3
  realloc_max_ratio: 1.1
  tau_s: 0.6
  w_time: 10.0
  lambda_heu: 5.0
  horizon_m: 7.0
  max_expansions: 20000
  replan_interval_s: 1.0
  check_fraction: 0.6666666666666666
  emergency_s: 1.0
