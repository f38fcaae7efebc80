# the configuration of: /tmp/saga_main_look eval --planners saga,saga-noppe,yopo --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/check_no_memory
{}
