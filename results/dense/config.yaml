# the configuration of: ./build/apps/saga/saga eval merge --out results/dense results/dense /work/fast_dense --set pillars.density_per_m2=0.125
pillars:
  density_per_m2: 0.125
