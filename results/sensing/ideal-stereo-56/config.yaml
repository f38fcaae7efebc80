# the configuration of: /tmp/bin3/saga eval --planners saga-stereo,saga-stereo+check --speeds 5,6 --episodes 50 --seed 1000 --threads 1 --models-dir /tmp/augm --out /tmp/s29/ideal-stereo-56
{}
