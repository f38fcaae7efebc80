# the configuration of: /tmp/s30/saga eval --planners saga-barrier+check --speeds 5,6 --episodes 50 --seed 1000 --threads 1 --models-dir /tmp/augm2b --set episode.plan_from=reanchor --set sensors.profile=vio --out vio-barrier-check-56
episode:
  plan_from: reanchor
sensors:
  profile: vio
