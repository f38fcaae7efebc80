# the configuration of: ./build/apps/saga/saga eval merge --out /tmp/s3/main-merged /tmp/s3/mA /tmp/s3/mN /tmp/s3/mC
{}
