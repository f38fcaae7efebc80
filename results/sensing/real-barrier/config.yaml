# the configuration of: runs/bin7/saga eval --planners saga-barrier,saga-barrier+check --speeds 2,3,4 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --set depth_filter.enabled=true --set sensors.profile=real --out runs/s40-real-barrier
episode:
  plan_from: reanchor
depth_filter:
  enabled: true
sensors:
  profile: real
