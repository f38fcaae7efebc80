# the configuration of: /tmp/old/build/apps/saga/saga eval --planners saga,saga-noppe,yopo,saga-barrier,saga+check,saga-noppe+check,yopo+check,saga-barrier+check --speeds 2,3,4,5,6 --episodes 50 --seed 1000 --threads 1 --out /tmp/repro/nets
{}
