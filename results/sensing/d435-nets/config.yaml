# the configuration of: /tmp/bin/saga eval --planners saga,saga+check,saga-noppe,yopo,saga-barrier --speeds 2,3,4 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --set sensors.profile=d435 --out /tmp/s29/d435-nets
episode:
  plan_from: reanchor
sensors:
  profile: d435
