# the configuration of: /tmp/saga_chk8 eval --planners saga,saga-noppe,yopo --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --threads 1 --set check.enabled=false --out results/experiments/paper_selection
check:
  enabled: false
