# the configuration of: /tmp/saga_final2 eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set check.clearance_m=0.6 --out results/experiments/check_variants/clearance0.6
check:
  clearance_m: 0.6
