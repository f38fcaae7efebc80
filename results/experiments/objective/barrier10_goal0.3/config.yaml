# the configuration of: /tmp/saga_bar eval --planners expert --speeds 2,4 --episodes 20 --seed 1000 --set cost.barrier=10 --set cost.goal=0.3 --threads 1 --out results/experiments/objective/barrier10_goal0.3
cost:
  barrier: 10
  goal: 0.3
