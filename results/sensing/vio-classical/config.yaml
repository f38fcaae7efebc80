# the configuration of: /tmp/bin3/saga eval --planners ego-planner,fast-planner --speeds 2,3,4 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --set sensors.profile=vio --out /tmp/s29/vio-classical
episode:
  plan_from: reanchor
sensors:
  profile: vio
