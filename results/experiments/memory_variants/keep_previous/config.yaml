# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set check.keep_previous=true --out results/experiments/memory_variants/keep_previous
# (flown by a build whose built-in default was keep_previous: true, without the --set)
check:
  keep_previous: true
