# the configuration of: /tmp/saga_final eval --planners saga,saga-noppe,yopo --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/main
{}
