# the configuration of: ./build/apps/saga/saga eval --planners saga-20ep,yopo-20ep --models-dir models/experiments --speeds 2,3,4 --episodes 50 --seed 1000 --out results/experiments/memory_20ep
# (the built-in defaults; flown on commit b9bf63c)
{}
