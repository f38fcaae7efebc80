# the configuration of: ./build/apps/saga/saga eval --planners saga-50ep+guide+check,saga-50ep-final+guide+check --models-dir MODELS --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.125 --out results/saga-50ep/dense
pillars:
  density_per_m2: 0.125
