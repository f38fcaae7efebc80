#!/usr/bin/env bash
# The compiler-dependent geometry check (issue 35): the libraries and the unit tests built with
# clang, no sanitizers, and without LibTorch (the geometry, planning, simulator and benchmark
# code, and the ONNX planner a board without LibTorch flies), under build-clang/, then their
# tests. GCC builds the main suite (scripts/test.sh) and clang the sanitizer one; this is clang
# at an optimising level with no instrumentation, where floating-point contraction and
# evaluation order differ from GCC's.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
CC=clang CXX=clang++ cmake -S . -B build-clang -G Ninja -DCMAKE_BUILD_TYPE=Release -DSAGA_WITH_TORCH=OFF \
  -DSAGA_BUILD_BENCHMARKS=OFF -DSAGA_WITH_ROS=OFF > /dev/null
cmake --build build-clang -j "$jobs"
ctest --test-dir build-clang --output-on-failure -j "$jobs" -E '^(replay_browser|consumer_)'
