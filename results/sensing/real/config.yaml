# the configuration of: build/apps/saga/saga eval merge --out /tmp/sens-real /tmp/real-complete --set episode.plan_from=reanchor --set depth_filter.enabled=true --set sensors.profile=real
episode:
  plan_from: reanchor
depth_filter:
  enabled: true
sensors:
  profile: real
