# the configuration of: ./build/apps/saga/saga eval merge --out results/main A B C
{}
