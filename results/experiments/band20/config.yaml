# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.surround_m=20 --set episode.map_margin_m=5 --out results/experiments/band20
pillars:
  surround_m: 20
episode:
  map_margin_m: 5
