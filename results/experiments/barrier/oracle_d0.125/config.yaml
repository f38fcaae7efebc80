# the configuration of: /tmp/saga_ev eval --planners saga-barrier+oracle --models-dir models/experiments --speeds 2,4 --episodes 20 --seed 1000 --set cost.barrier=10 --out results/experiments/barrier/oracle_d0.125
cost:
  barrier: 10
