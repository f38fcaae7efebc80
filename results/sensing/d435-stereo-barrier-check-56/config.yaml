# the configuration of: /tmp/saga-bin eval merge --out d435-stereo-barrier-check-56 d435-stereo-barrier-check-56-0 d435-stereo-barrier-check-56-1
{}
