# the configuration of: /tmp/bin3/saga eval --planners saga-stereo --speeds 2,3,4 --episodes 50 --seed 1000 --threads 1 --models-dir /tmp/augm --set episode.plan_from=reanchor --set sensors.profile=d435 --out /tmp/s29/d435-stereo
episode:
  plan_from: reanchor
sensors:
  profile: d435
