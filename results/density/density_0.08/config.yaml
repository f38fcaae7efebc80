# the configuration of: ./build/apps/saga/saga eval --planners saga,saga-noppe,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.08 --out results/density/density_0.08
pillars:
  density_per_m2: 0.08
