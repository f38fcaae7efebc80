# the configuration of: ./build/apps/saga/saga eval merge --out /tmp/s3/dense-merged2 /tmp/s3/dA /tmp/s3/dN /tmp/s3/dB /tmp/s3/dC
{}
