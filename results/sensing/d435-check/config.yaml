# the configuration of: /tmp/s30/saga eval merge --out d435-check d435-check-0 d435-check-1
{}
