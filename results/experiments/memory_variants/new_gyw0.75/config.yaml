# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set episode.goal_yaw_weight=0.75 --out results/experiments/memory_variants/new_gyw0.75
episode:
  goal_yaw_weight: 0.75
