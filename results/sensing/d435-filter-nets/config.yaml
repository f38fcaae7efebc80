# the configuration of: /tmp/bin/saga eval --planners saga,saga+check,saga-noppe,yopo,saga-barrier --speeds 2,4 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --set sensors.profile=d435 --set depth_filter.enabled=true --out /tmp/s29/d435-filter-nets
episode:
  plan_from: reanchor
sensors:
  profile: d435
depth_filter:
  enabled: true
