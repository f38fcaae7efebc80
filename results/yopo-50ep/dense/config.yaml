# the configuration of: ./build/apps/saga/saga eval --planners yopo-50ep+guide+check,yopo-50ep-final+guide+check --models-dir /tmp/md3 --speeds 2,3,4 --episodes 50 --seed 1000 --set pillars.density_per_m2=0.125 --out /tmp/c2/yopo50-dense
pillars:
  density_per_m2: 0.125
