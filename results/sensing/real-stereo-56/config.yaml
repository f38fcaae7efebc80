# the configuration of: /tmp/bin3/saga eval --planners saga-stereo,saga-stereo+check --speeds 5,6 --episodes 50 --seed 1000 --threads 1 --models-dir /tmp/augm --set episode.plan_from=reanchor --set depth_filter.enabled=true --set sensors.profile=real --out /tmp/s29/real-stereo-56
episode:
  plan_from: reanchor
depth_filter:
  enabled: true
sensors:
  profile: real
