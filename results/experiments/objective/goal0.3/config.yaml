# the configuration of: /tmp/saga_q eval --planners expert --speeds 2,4 --episodes 20 --seed 1000 --set cost.goal=0.3 --out results/experiments/objective/goal0.3
cost:
  goal: 0.3
