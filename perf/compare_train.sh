#!/usr/bin/env bash
# The training step side by side in one run, in alternating rounds: the C++ step (BM_TrainStep,
# SAGA compact, batch 16, the tuned allocator, fused AdamW), optionally the same benchmark of
# another build (OLD=path/to/bench_train, or the bench_plan of a commit before the training benchmarks moved
# to bench_train; an earlier one still, whose benchmark
# name has no optimiser argument), and the PyTorch twin's eager step (perf/pytorch/time_train_twin.py:
# the same network in training mode, saga's cost ported, clipping, AdamW), all with THREADS threads;
# where the CPU has bfloat16 instructions, also the C++ step with train.precision: bf16
# (BM_TrainStep/0/1/1/1/1) and the twin under torch.autocast's bfloat16. The C++ steps are the
# defaults' (train.fused_norm: the batch norm + ReLU fused, the last argument 1); NORM=1 adds the
# fp32 step with LibTorch's batch norm and ReLU (BM_TrainStep/0/1/1/0/0) beside it.
#
#   perf/compare_train.sh [BUILD_DIR]      (env: ROUNDS=3 THREADS=2 OLD= NORM=)
#
# Prints each round's figures, then the medians and ratios. Run it on an otherwise idle machine:
# LibTorch's OpenMP threads spin, and a second busy process slows both sides several times.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
rounds=${ROUNDS:-3}
threads=${THREADS:-2}
old=${OLD:-}
norm=${NORM:-}
bench="$build/perf/bench_train"
dump="$build/tests/train_step_dump"
[ -x "$bench" ] || { echo "compare_train.sh: $bench not found (scripts/build.sh builds it)" >&2; exit 1; }
[ -x "$dump" ] || { echo "compare_train.sh: $dump not found (scripts/build.sh builds it)" >&2; exit 1; }
py=$(perf/pytorch/find_python.sh) || { echo "compare_train.sh: no python3 with torch and yaml" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$dump" models/saga.pt "$work/dump" > /dev/null   # the ESDF, anchors and weights the twin's cost uses

ms() { sed -n 's/.*real_time *\([0-9.]*\) ms.*/\1/p' | head -1; }
bf16=$(grep -qw 'avx512_bf16\|amx_bf16' /proc/cpuinfo 2>/dev/null && echo 1 || echo)
cpp=() olds=() pys=() cbs=() pbs=() norms=()
for round in $(seq "$rounds"); do
  c=$(OMP_NUM_THREADS=$threads "$bench" --benchmark_filter='BM_TrainStep/0/1/1/0/1/' --benchmark_min_time=4 2>/dev/null | ms)
  cpp+=("$c")
  line="round $round: C++ ${c} ms"
  if [ -n "$norm" ]; then
    cn=$(OMP_NUM_THREADS=$threads "$bench" --benchmark_filter='BM_TrainStep/0/1/1/0/0/' --benchmark_min_time=4 2>/dev/null | ms)
    norms+=("$cn")
    line="$line, C++ LibTorch's norm ${cn} ms"
  fi
  if [ -n "$bf16" ]; then
    cb=$(OMP_NUM_THREADS=$threads "$bench" --benchmark_filter='BM_TrainStep/0/1/1/1/1/' --benchmark_min_time=4 2>/dev/null | ms)
    cbs+=("$cb")
    line="$line, C++ bf16 ${cb} ms"
  fi
  if [ -n "$old" ]; then  # an earlier build's name has no precision (or no optimiser) argument
    o=$(OMP_NUM_THREADS=$threads "$old" --benchmark_filter='BM_TrainStep/0/1/(1/|1/0/|1/0/0/)?real_time' --benchmark_min_time=4 2>/dev/null | ms)
    olds+=("$o")
    line="$line, earlier C++ ${o} ms"
  fi
  p=$("$py" perf/pytorch/time_train_twin.py --model models/saga.pt --esdf "$work/dump/default" --batch 16 \
        --threads "$threads" --iters 60 | sed -n 's/.*median_ms=\([0-9.]*\).*/\1/p')
  pys+=("$p")
  line="$line, PyTorch eager ${p} ms"
  if [ -n "$bf16" ]; then
    pb=$("$py" perf/pytorch/time_train_twin.py --model models/saga.pt --esdf "$work/dump/default" --batch 16 \
          --threads "$threads" --iters 60 --bf16 | sed -n 's/.*median_ms=\([0-9.]*\).*/\1/p')
    pbs+=("$pb")
    line="$line, PyTorch eager bf16 ${pb} ms"
  fi
  echo "$line" >&2
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
mc=$(median "${cpp[@]}") mp=$(median "${pys[@]}")
echo "training step, SAGA compact, batch 16, $threads threads, medians of $rounds rounds:"
echo "  C++ (fused)       $mc ms   $(awk -v m="$mc" 'BEGIN {printf "%.0f samples/s", 16000 / m}')"
if [ -n "$norm" ]; then
  mn=$(median "${norms[@]}")
  echo "  C++, LibTorch's batch norm + ReLU  $mn ms   fused / LibTorch's: $(awk -v a="$mc" -v b="$mn" 'BEGIN {printf "%.2f", a / b}')x time"
fi
if [ -n "$old" ]; then
  mo=$(median "${olds[@]}")
  echo "  earlier C++       $mo ms   $(awk -v m="$mo" 'BEGIN {printf "%.0f samples/s", 16000 / m}')   now / earlier: $(awk -v a="$mc" -v b="$mo" 'BEGIN {printf "%.2f", a / b}')x time"
fi
echo "  PyTorch eager     $mp ms   $(awk -v m="$mp" 'BEGIN {printf "%.0f samples/s", 16000 / m}')   C++ / PyTorch: $(awk -v a="$mc" -v b="$mp" 'BEGIN {printf "%.2f", a / b}')x time"
if [ -n "$bf16" ]; then
  mcb=$(median "${cbs[@]}") mpb=$(median "${pbs[@]}")
  echo "  C++ (fused) bf16  $mcb ms   $(awk -v m="$mcb" 'BEGIN {printf "%.0f samples/s", 16000 / m}')   bf16 / fp32: $(awk -v a="$mcb" -v b="$mc" 'BEGIN {printf "%.2f", a / b}')x time"
  echo "  PyTorch eager bf16 $mpb ms   $(awk -v m="$mpb" 'BEGIN {printf "%.0f samples/s", 16000 / m}')   C++ bf16 / PyTorch bf16: $(awk -v a="$mcb" -v b="$mpb" 'BEGIN {printf "%.2f", a / b}')x time"
fi
