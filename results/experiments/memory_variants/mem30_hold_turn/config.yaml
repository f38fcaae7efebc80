# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 1000 --set check.memory_frames=30 --set episode.look_until_reached=true --set check.keep_turning=true --out results/experiments/memory_variants/mem30_hold_turn
check:
  memory_frames: 30
  keep_turning: true
episode:
  look_until_reached: true
