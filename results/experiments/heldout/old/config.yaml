# the configuration of: ./build/apps/saga/saga eval --planners saga,yopo --speeds 2,3,4 --episodes 50 --seed 5000 --set check.memory_frames=0 --set episode.look_until_reached=false --set check.keep_turning=false --out results/experiments/heldout/old
check:
  memory_frames: 0
  keep_turning: false
episode:
  look_until_reached: false
