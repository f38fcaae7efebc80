# the configuration of: /tmp/saga_final2 eval --planners saga-20ep,saga-noppe-20ep,yopo-20ep --models-dir models/experiments --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/experiments/look_20ep
{}
