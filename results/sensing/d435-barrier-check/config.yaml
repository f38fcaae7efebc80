# the configuration of: /tmp/s30/saga eval merge --out d435-barrier-check d435-barrier-check-0 d435-barrier-check-1
{}
