# the configuration of: /tmp/saga_ev eval --planners saga-barrier --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/barrier/d0.125
{}
