# the configuration of: ./build/apps/saga/saga eval --planners saga-barrier-50ep,saga-barrier-50ep-final,saga-barrier-50ep+check --models-dir /tmp/s5/MODELS --speeds 2,3,4 --episodes 50 --seed 1000 --out results/saga-barrier-50ep/main
{}
