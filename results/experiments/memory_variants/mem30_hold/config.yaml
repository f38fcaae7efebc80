# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set check.memory_frames=30 --set episode.look_until_reached=true --out results/experiments/memory_variants/mem30_hold
check:
  memory_frames: 30
episode:
  look_until_reached: true
