# the configuration of: /tmp/saga_lat eval --planners expert+check --speeds 2,4 --episodes 20 --seed 1000 --threads 1 --set cost.goal_lateral=0 --out results/experiments/goal_lateral/wl0
cost:
  goal_lateral: 0
