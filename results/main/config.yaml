# the configuration of: build/apps/saga/saga eval merge --out /tmp/main-new runs/main-merged runs/main-barrier
{}
