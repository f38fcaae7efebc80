#!/usr/bin/env bash
# The planning step of each shipped network on every kernel path of this x86 build, side by side
# in one run (docs/performance.md: what an ARM board, which runs only the portable kernels, can
# expect): LibTorch's path (oneDNN backbone, this project's head kernels) and the ONNX path
# (saga export, OpenCV's DNN module), each with
#   widest:   whatever the CPU has (AVX-512 here),
#   avx2:     SAGA_MAX_ISA=avx2, oneDNN capped at AVX2, OpenCV's AVX-512 dispatch off,
#   portable: SAGA_MAX_ISA=scalar (the head's plain loops), oneDNN capped at SSE4.1 (its lowest x86
#             level), OpenCV's dispatch off down to its baseline (SSE2).
# The paths alternate within each round; the table gives each path's median over the rounds of
# BM_PlanningStep / BM_OnnxPlanningStep's per-step median (one thread, batch 1).
# Usage: perf/portable.sh [BUILD_DIR] [ROUNDS]   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
rounds=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for m in saga saga-noppe yopo; do
  "$build/apps/saga/saga" export --model "models/$m.pt" --onnx "$work/$m.onnx" > /dev/null
done
py=$(perf/pytorch/find_python.sh)
avx512_off="AVX512F,AVX512-COMMON,AVX512-SKX"
below_avx2="AVX2,FMA3,AVX,FP16,SSE4.2,SSE4.1,POPCNT,SSSE3"
for r in $(seq "$rounds"); do
  for path in widest avx2 portable; do
    case $path in
      widest) env=(SAGA_MAX_ISA=avx512) ;;
      avx2) env=(SAGA_MAX_ISA=avx2 DNNL_MAX_CPU_ISA=AVX2 ONEDNN_MAX_CPU_ISA=AVX2 OPENCV_CPU_DISABLE="$avx512_off") ;;
      portable) env=(SAGA_MAX_ISA=scalar DNNL_MAX_CPU_ISA=SSE41 ONEDNN_MAX_CPU_ISA=SSE41
                     OPENCV_CPU_DISABLE="$avx512_off,$below_avx2") ;;
    esac
    env "${env[@]}" SAGA_BENCH_ONNX_DIR="$work" "$build/perf/bench_plan" \
      --benchmark_filter='BM_PlanningStep/[0-2]/0$|BM_OnnxPlanningStep/[0-2]$' --benchmark_min_time=0.5 \
      --benchmark_format=json 2> /dev/null > "$work/$path.$r.json"
  done
done
"$py" - "$work" "$rounds" <<'PY'
import glob, json, os, statistics, sys
work, rounds = sys.argv[1], int(sys.argv[2])
names = {0: "saga", 1: "saga-noppe", 2: "yopo"}
med = {}
for path in ("widest", "avx2", "portable"):
    for r in range(1, rounds + 1):
        for b in json.load(open(os.path.join(work, f"{path}.{r}.json")))["benchmarks"]:
            if "median_us" not in b:
                continue
            parts = b["name"].split("/")
            key = ("ONNX, OpenCV DNN" if parts[0] == "BM_OnnxPlanningStep" else "LibTorch", names[int(parts[1])])
            med.setdefault((path, key), []).append(b["median_us"])
rows = sorted({k for _, k in med}, key=lambda k: (k[0] != "LibTorch", list(names.values()).index(k[1])))
print(f"| planning step, median of {rounds} rounds (us) | widest (AVX-512) | AVX2 | portable | portable / widest |")
print("|---|---:|---:|---:|---:|")
for k in rows:
    v = [statistics.median(med[(p, k)]) if (p, k) in med else float("nan") for p in ("widest", "avx2", "portable")]
    print(f"| {k[1]}, {k[0]} | {v[0]:.0f} | {v[1]:.0f} | {v[2]:.0f} | {v[2] / v[0]:.1f}x |")
PY
