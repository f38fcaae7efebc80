# the configuration of: /tmp/s30/saga eval merge --out d435-filter-3 d435-filter-3-0 d435-filter-3-1
{}
