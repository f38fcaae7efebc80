# the configuration of: build/apps/saga/saga eval merge --out /tmp/dense-new runs/dense-all runs/dense-barrier
{}
