# the configuration of: /tmp/saga_ev eval --planners saga-barrier --models-dir models/experiments --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.05 --out results/experiments/barrier/d0.05
pillars:
  density_per_m2: 0.05
