# the configuration of: /tmp/saga_q eval --planners saga,saga-noppe,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.125 --out results/density/density_0.125
pillars:
  density_per_m2: 0.125
