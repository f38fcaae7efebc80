dataset:
  maps: 1
  samples_per_map: 2
  seed: 1
  map_size_x_m: 24
  map_size_y_m: 24
  z_max_m: 6
  pillar_density_min: 0.059999999999999998
  pillar_density_max: 0.20000000000000001
  forest_density_min: 0.040000000000000001
  forest_density_max: 0.12
  forest_fraction: 0.5
  pose_margin_m: 4
  pose_z_min_m: 0.5
  pose_z_max_m: 4
  min_clearance_m: 0.5
  attitude_sigma_deg: 10
  esdf_resolution_m: 0.20000000000000001
  esdf_above_m: 6
  png_compression: 3
camera:
  width: 160
  height: 96
  hfov_deg: 90
  max_range_m: 20
  pitch_deg: 0
format: saga-dataset
version: 1
samples: 2
bytes: 4370172
depth: 16-bit PNG, millimetres, 0 = no return
maps:
  - {name: map_0000, generator: pillars, seed: 16426749733908472274, density_per_m2: 0.18497779884880858, samples: 2}
