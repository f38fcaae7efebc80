#!/usr/bin/env bash
# The sanitizer build: the libraries, the unit tests and the fuzz targets with clang's
# AddressSanitizer and UndefinedBehaviorSanitizer (any report fails), under build-asan/.
#   scripts/sanitize.sh            build, then run the unit tests
#   scripts/sanitize.sh build      build only
# LibTorch's own code is not instrumented; the leak checker is off because LibTorch keeps
# process-lifetime allocations.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" -DSAGA_BUILD_FUZZERS=ON -DSAGA_BUILD_BENCHMARKS=OFF \
  -DSAGA_BUILD_APPS=OFF ${SAGA_SANITIZE_CMAKE_ARGS:-} > /dev/null
cmake --build build-asan -j "$jobs"
[ "${1:-}" = build ] && exit 0
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left to the unsanitized suite: the command-line tests (no executable here), and the whole
# closed-loop flights and training runs, which take minutes each under ASan with the fuzzers'
# coverage instrumentation (FastFlight's 2 m/s flight: 427 s). Their units are all run here.
slow='^(cli_|consumer_)|Flight\.ReachesTheGoal|^Trainer\.(Writes|SameSeed|InitFrom|Cosine|Manifest)|^Dataset\.(Deterministic|Resumes)|^MapBank\.Training|^ClosedLoop\.Training|^PlanFromFlights\.'
ctest --test-dir build-asan --output-on-failure -j "$jobs" -E "$slow"
