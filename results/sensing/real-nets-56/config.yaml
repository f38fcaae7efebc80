# the configuration of: build/apps/saga/saga eval merge --out /tmp/s29/real-nets-56 /tmp/s29/real-nets-56-0 /tmp/s29/real-nets-56-1
{}
