# the configuration of: ./build/apps/saga/saga eval --planners saga-seed1,saga-seed1+check,saga-seed1-final,saga-seed1-final+check --models-dir /tmp/s5/MODELS --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/saga-seed1/main
{}
