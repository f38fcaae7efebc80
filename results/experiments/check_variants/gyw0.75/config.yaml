# the configuration of: /tmp/saga_look eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set episode.goal_yaw_weight=0.75 --out results/experiments/check_variants/gyw0.75
episode:
  goal_yaw_weight: 0.75
