# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set check.memory_frames=30 --set episode.max_yaw_from_velocity_deg=35 --out results/experiments/memory_variants/mem30_yaw35
check:
  memory_frames: 30
episode:
  max_yaw_from_velocity_deg: 35
