# the configuration of: /tmp/bin/saga eval --planners saga --speeds 4 --episodes 50 --seed 1000 --threads 1 --out results/replays --replay 25
{}
