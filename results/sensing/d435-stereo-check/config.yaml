# the configuration of: /tmp/s30/saga eval merge --out d435-stereo-check d435-stereo-check-0 d435-stereo-check-1
{}
