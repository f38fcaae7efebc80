# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set episode.goal_yaw_weight=0.75 --set episode.max_yaw_from_velocity_deg=35 --out results/experiments/memory_variants/new_gyw0.75_yaw35
episode:
  goal_yaw_weight: 0.75
  max_yaw_from_velocity_deg: 35
