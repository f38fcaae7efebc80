# the configuration of: /tmp/s30/saga eval merge --out d435-filter-classical d435-filter-classical-0 d435-filter-classical-1
{}
