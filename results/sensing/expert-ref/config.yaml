# the configuration of: /tmp/bin3/saga eval --planners expert --speeds 2,4 --episodes 50 --seed 1000 --threads 1 --out /tmp/s29/expert-ref
{}
