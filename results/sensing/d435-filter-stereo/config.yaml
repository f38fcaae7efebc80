# the configuration of: /tmp/s30/saga eval merge --out d435-filter-stereo d435-filter-stereo-0 d435-filter-stereo-1
{}
