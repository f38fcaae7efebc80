# the configuration of: /tmp/saga_look eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set episode.goal_yaw_weight=1.0 --out results/experiments/check_variants/gyw1.0
episode:
  goal_yaw_weight: 1.0
