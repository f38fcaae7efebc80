# the configuration of: /tmp/bin3/saga eval --planners saga-noppe,yopo,saga-noppe+check,yopo+check --speeds 2,3,4 --episodes 50 --seed 1000 --threads 1 --set episode.plan_from=reanchor --set depth_filter.enabled=true --set sensors.profile=real --out /tmp/s29/real-noppe-yopo
episode:
  plan_from: reanchor
depth_filter:
  enabled: true
sensors:
  profile: real
