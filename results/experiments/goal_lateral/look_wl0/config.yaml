# the configuration of: /tmp/saga_final1 eval --planners expert+check --speeds 2,4 --episodes 20 --seed 1000 --threads 1 --set cost.goal_lateral=0 --out results/experiments/goal_lateral/look_wl0
cost:
  goal_lateral: 0
