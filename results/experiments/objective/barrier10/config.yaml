# the configuration of: /tmp/saga_bar eval --planners expert --speeds 2,4 --episodes 20 --seed 1000 --set cost.barrier=10 --out results/experiments/objective/barrier10
cost:
  barrier: 10
