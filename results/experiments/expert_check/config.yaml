# the configuration of: ./build/apps/saga/saga eval --planners expert --speeds 2,3,4 --episodes 50 --seed 1000 --out results/experiments/expert_check
# (the built-in defaults; flown on commit b9bf63c)
{}
