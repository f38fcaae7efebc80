# the configuration of: /tmp/s30/saga eval merge --out expert-real expert-real-0 expert-real-1
{}
