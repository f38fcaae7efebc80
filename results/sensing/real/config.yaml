# the configuration of: runs/bin6/saga eval --planners saga,saga+check,ego-planner,fast-planner --speeds 2,3,4 --episodes 50 --seed 1000 --set episode.plan_from=reanchor --set depth_filter.enabled=true --set sensors.profile=real --out runs/sensing-real
episode:
  plan_from: reanchor
depth_filter:
  enabled: true
sensors:
  profile: real
