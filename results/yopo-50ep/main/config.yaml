# the configuration of: ./build/apps/saga/saga eval --planners yopo-50ep,yopo-50ep+check,yopo-50ep-final,yopo-50ep-final+check --models-dir /tmp/md3 --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --out /tmp/c2/yopo50-main
{}
