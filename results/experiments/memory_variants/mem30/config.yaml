# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set check.memory_frames=30 --out results/experiments/memory_variants/mem30
check:
  memory_frames: 30
