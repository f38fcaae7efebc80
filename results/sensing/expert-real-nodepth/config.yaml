# the configuration of: /tmp/s30/saga eval --planners expert --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --threads 1 --models-dir /tmp/augm2b --set episode.plan_from=reanchor --set depth_filter.enabled=true --set sensors.profile=real --set sensors.depth=off --out expert-real
episode:
  plan_from: reanchor
depth_filter:
  enabled: true
sensors:
  profile: real
  depth: off
