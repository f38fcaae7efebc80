# the configuration of: build/apps/saga/saga eval merge --out /tmp/s29/d435-56 /tmp/s29/d435-56-0 /tmp/s29/d435-56-1
{}
