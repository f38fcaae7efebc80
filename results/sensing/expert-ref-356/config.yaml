# the configuration of: /tmp/s30/saga eval --planners expert --speeds 3,5,6 --episodes 50 --seed 1000 --threads 1 --models-dir /tmp/augm2b --out expert-ref-356
{}
