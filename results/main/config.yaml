# the configuration of: ./build/apps/saga/saga eval merge --out results/main results/main /work/fast_main
{}
