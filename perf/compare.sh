#!/usr/bin/env bash
# The C++ planner against its PyTorch twin (perf/pytorch/), side by side in one run:
#   C++ step (the whole planning step), C++ forward (the inference form), the C++ trainable form,
#   Python eager and Python frozen TorchScript (trace + freeze + optimize_for_inference),
# for each shipped model at batch 1 and 16, one thread, every process pinned to the same core,
# in alternating rounds; then the medians and ratios (perf/pytorch/summarize.py).
#
#   perf/compare.sh [BUILD_DIR] [OUT.md]      (env: ROUNDS=3 ITERS=300 CPU=0 MODELS="saga saga-noppe yopo")
#
# Needs bench_forward (built with the benchmarks) and Debian's python3-torch; takes ~3 min.
set -euo pipefail
cd "$(dirname "$0")/.."

build=${1:-build}
out=${2:-}
rounds=${ROUNDS:-3}
iters=${ITERS:-300}
cpu=${CPU:-0}
models=${MODELS:-"saga saga-noppe yopo"}
tool="$build/perf/bench_forward"

[ -x "$tool" ] || { echo "compare.sh: $tool not found (scripts/build.sh builds it)" >&2; exit 1; }
py=$(perf/pytorch/find_python.sh) || { echo "compare.sh: no python3 with torch and yaml (apt-get install python3-torch python3-yaml)" >&2; exit 1; }
for m in $models; do
  [ -f "models/$m.pt" ] || { echo "compare.sh: models/$m.pt not found" >&2; exit 1; }
done
pin=()
if command -v taskset >/dev/null && taskset -c "$cpu" true 2>/dev/null; then pin=(taskset -c "$cpu"); fi

log=$(mktemp)
trap 'rm -f "$log"' EXIT
run() { "${pin[@]}" "$@" >>"$log" 2>/dev/null || { echo "compare.sh: failed: $*" >&2; exit 1; }; }

for round in $(seq "$rounds"); do
  echo "compare.sh: round $round of $rounds" >&2
  run "$tool" --mode peak
  for m in $models; do
    for batch in 1 16; do
      n=$iters
      if [ "$batch" -gt 1 ]; then n=$(( iters / 6 > 20 ? iters / 6 : 20 )); fi
      # The step's p99 from at least 1,000 calls: over 300 it is the third-worst call, mostly noise.
      if [ "$batch" -eq 1 ]; then run "$tool" --model "models/$m.pt" --mode step --iters $(( n > 1000 ? n : 1000 )); fi
      run "$tool" --model "models/$m.pt" --mode forward --batch "$batch" --iters "$n"
      run "$tool" --model "models/$m.pt" --mode trainable --batch "$batch" --iters "$n"
      run "$py" perf/pytorch/time_twin.py --model "models/$m.pt" --mode eager --batch "$batch" --iters "$n"
      run "$py" perf/pytorch/time_twin.py --model "models/$m.pt" --mode frozen --batch "$batch" --iters "$n"
    done
  done
done

{
  echo "Measured $(date -u +%Y-%m-%d) on $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //') " \
       "($(nproc) cores), LibTorch/PyTorch $("$py" -c 'import torch; print(torch.__version__)'), by perf/compare.sh."
  echo
  "$py" perf/pytorch/summarize.py "$log"
} | if [ -n "$out" ]; then tee "$out.tmp" && mv "$out.tmp" "$out"; else cat; fi
