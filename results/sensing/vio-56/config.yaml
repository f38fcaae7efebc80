# the configuration of: /tmp/bin3/saga eval --planners saga,saga+check,saga-noppe,yopo,saga-barrier,saga-stereo,ego-planner,fast-planner --speeds 5,6 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --models-dir /tmp/augm2b --set sensors.profile=vio --out /tmp/s29/vio-56
episode:
  plan_from: reanchor
sensors:
  profile: vio
