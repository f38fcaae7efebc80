# the configuration of: /tmp/bin3/saga eval --planners expert --speeds 2,4 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --set sensors.profile=latency --out /tmp/s29/expert-latency
episode:
  plan_from: reanchor
sensors:
  profile: latency
