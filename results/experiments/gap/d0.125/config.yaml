# the configuration of: /tmp/saga_q eval --planners saga,saga+oracle,expert --speeds 2,4 --episodes 20 --seed 1000 --out results/experiments/gap/d0.125
{}
