# the configuration of: /tmp/saga_q eval --planners saga,saga+oracle,expert --speeds 2,4 --episodes 20 --seed 1000 --set pillars.density_per_m2=0.05 --out results/experiments/gap/d0.05
pillars:
  density_per_m2: 0.05
