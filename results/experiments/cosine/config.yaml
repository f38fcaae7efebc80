# the configuration of: /tmp/saga_q eval --planners saga-cosine --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/cosine
{}
