# the configuration of: /tmp/s30/saga eval merge --out expert-d435-56 expert-d435-56-0 expert-d435-56-1
{}
