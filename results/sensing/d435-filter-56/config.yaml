# the configuration of: /tmp/s30/saga eval merge --out d435-filter-56 d435-filter-56-0 d435-filter-56-1
{}
