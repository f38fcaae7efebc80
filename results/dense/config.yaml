# the configuration of: ./build/apps/saga/saga eval --planners saga,saga-noppe,yopo,ego-planner,fast-planner,saga+check,saga-noppe+check,yopo+check --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.125 --out results/dense
pillars:
  density_per_m2: 0.125
