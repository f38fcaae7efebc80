# the configuration of: ./build/apps/saga/saga eval --planners saga-50ep,saga-50ep+check,saga-50ep-final,saga-50ep-final+check --models-dir MODELS --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out results/saga-50ep/main
{}
