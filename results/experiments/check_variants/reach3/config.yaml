# the configuration of: /tmp/saga_reach eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --out results/experiments/check_variants/reach3
{}
