# the configuration of: /tmp/bin/saga eval --planners saga,saga+check,saga-noppe,yopo,saga-barrier --speeds 2,3,4 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --set sensors.profile=latency --out /tmp/s29/latency-nets
episode:
  plan_from: reanchor
sensors:
  profile: latency
