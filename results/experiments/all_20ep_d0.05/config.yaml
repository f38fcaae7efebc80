# the configuration of: /tmp/saga_q eval --planners saga-20ep,saga-noppe-20ep,yopo-20ep --models-dir models/experiments --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.05 --out results/experiments/all_20ep_d0.05
pillars:
  density_per_m2: 0.05
