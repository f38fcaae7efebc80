# the configuration of: ./build/apps/saga/saga eval --planners saga-20ep --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/saga_20ep
{}
