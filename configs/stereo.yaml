# A vehicle with a stereo depth camera (a RealSense D435 or the like), merged over the defaults:
# the speckle filter on every frame before any planner (docs/benchmark.md, "Under a vehicle's
# sensors"). Fly it with the network trained on stereo depth through the depth check:
#   saga eval --planners saga-stereo+check --config configs/stereo.yaml --set sensors.profile=real ...
#   scripts/roslaunch.sh vehicle.launch planner:=saga-stereo+check config:=$PWD/configs/stereo.yaml ...
depth_filter:
  enabled: true
