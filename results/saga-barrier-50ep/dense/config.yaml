# the configuration of: ./build/apps/saga/saga eval --planners saga-barrier-50ep+guide+check --models-dir /tmp/s5/MODELS --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.125 --out results/saga-barrier-50ep/dense
pillars:
  density_per_m2: 0.125
