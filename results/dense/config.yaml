# the configuration of: ./build/apps/saga/saga eval merge --out /tmp/ev/merged /tmp/ev/final/A /tmp/ev/final/B /tmp/ev/final/C
{}
