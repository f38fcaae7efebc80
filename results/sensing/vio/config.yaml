# the configuration of: runs/bin5/saga eval --planners saga,saga-noppe,yopo,saga+check,saga-noppe+check,yopo+check,expert --speeds 2,3,4 --episodes 50 --seed 1000 --set episode.plan_from=reanchor --set sensors.profile=vio --out runs/sensing-vio
episode:
  plan_from: reanchor
sensors:
  profile: vio
