# the configuration of: build/apps/saga/saga eval merge --out /tmp/s29/real-fast /tmp/s29/real-fast-0 /tmp/s29/real-fast-1
{}
