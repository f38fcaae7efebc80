# the configuration of: /tmp/saga-bin eval merge --out expert-d435-filter expert-d435-filter-0 expert-d435-filter-1
{}
