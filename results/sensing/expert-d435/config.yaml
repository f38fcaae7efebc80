# the configuration of: /tmp/s30/saga eval merge --out expert-d435 expert-d435-0 expert-d435-1
{}
