#!/usr/bin/env bash
# The compiler-dependent geometry check: the libraries and their unit tests built with
# clang at -O2, no sanitizers and no LibTorch (the geometry, mapping, planning, simulator and
# benchmark code, and the ONNX planner a board without LibTorch flies), under build-clang/, and
# run. GCC builds the main suite (scripts/test.sh) and clang the sanitizer one; this is clang
# optimising with no instrumentation, where floating-point contraction and evaluation order may
# differ from GCC's (the depth-check tests that once failed only with clang are among these).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
CC=clang CXX=clang++ cmake -S . -B build-clang -G Ninja -DCMAKE_BUILD_TYPE=Release -DSAGA_WITH_TORCH=OFF \
  -DSAGA_BUILD_BENCHMARKS=OFF -DSAGA_BUILD_APPS=OFF -DSAGA_WITH_ROS=OFF > /dev/null
tests=(test_core test_world test_mapping test_plan test_sim test_bench)
cmake --build build-clang -j "$jobs" --target "${tests[@]}"
for t in "${tests[@]}"; do
  build-clang/tests/$t --gtest_brief=1 || { echo "clang_check: $t failed" >&2; exit 1; }
done
echo "clang_check: ${tests[*]} passed (clang, -O2, no sanitizers, no LibTorch)"
