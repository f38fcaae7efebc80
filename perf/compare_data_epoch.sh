#!/usr/bin/env bash
# A real `saga train --data` epoch beside the PyTorch twin's eager training step, in one run, in
# alternating rounds: a seeded dataset (MAPS maps x PER_MAP samples, made once in a temporary
# folder, its depth store made by a first one-step run), then per round one epoch of `saga train
# --data` for each precision (SAGA, batch 16, THREADS LibTorch threads, the defaults otherwise,
# validation included) and the twin's eager step (perf/pytorch/time_train_twin.py, the same
# threads and batch). The epoch's rate is the one `saga train` prints (its samples over its wall
# time); the twin's is its median step.
#
#   perf/compare_data_epoch.sh [BUILD_DIR]   (env: ROUNDS=2 THREADS=2 MAPS=8 PER_MAP=1000 PRECISIONS="fp32 bf16")
#
# bf16 is skipped on a CPU without AVX512_BF16 or AMX. Run it on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
rounds=${ROUNDS:-2}
threads=${THREADS:-2}
maps=${MAPS:-8}
per_map=${PER_MAP:-1000}
precisions=${PRECISIONS:-fp32 bf16}
saga="$build/apps/saga/saga"
dump="$build/tests/train_step_dump"
[ -x "$saga" ] || { echo "compare_data_epoch.sh: $saga not found (scripts/build.sh builds it)" >&2; exit 1; }
[ -x "$dump" ] || { echo "compare_data_epoch.sh: $dump not found (scripts/build.sh builds it)" >&2; exit 1; }
py=$(perf/pytorch/find_python.sh) || { echo "compare_data_epoch.sh: no python3 with torch and yaml" >&2; exit 1; }
grep -qw 'avx512_bf16\|amx_bf16' /proc/cpuinfo 2>/dev/null || precisions=${precisions//bf16/}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$dump" models/saga.pt "$work/dump" > /dev/null   # the ESDF, anchors and weights the twin's cost uses
"$saga" dataset --out "$work/data" --maps "$maps" --samples-per-map "$per_map" --seed 5 > /dev/null 2>&1
train=(train --arch saga --data "$work/data" --batch 16 --epochs 1 --set train.threads="$threads")
"$saga" "${train[@]}" --out "$work/warm" --max-steps 1 > /dev/null 2>&1 || true   # makes the depth store
[ -d "$work/data/depth" ] || { echo "compare_data_epoch.sh: the first run made no depth store" >&2; exit 1; }

declare -A epoch
twin=()
for round in $(seq "$rounds"); do
  line="round $round:"
  for p in $precisions; do
    out=$("$saga" "${train[@]}" --set train.precision="$p" --out "$work/run_${p}_$round" 2>/dev/null)
    r=$(printf '%s\n' "$out" | sed -n 's/.* steps, \([0-9.]*\) samples\/s,.*/\1/p' | head -1)
    [ -n "$r" ] || { echo "compare_data_epoch.sh: no rate in the $p epoch's output" >&2; exit 1; }
    epoch[$p]="${epoch[$p]:-} $r"
    line="$line saga train --data $p $r samples/s,"
  done
  t=$("$py" perf/pytorch/time_train_twin.py --model models/saga.pt --esdf "$work/dump/default" --batch 16 \
        --threads "$threads" --iters 60 | sed -n 's/.*samples_per_s=\([0-9.]*\).*/\1/p')
  twin+=("$t")
  echo "$line PyTorch eager step $t samples/s" >&2
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
mt=$(median "${twin[@]}")
samples=$((maps * per_map))
echo "dataset of $samples samples, $threads threads, medians of $rounds rounds:"
echo "  PyTorch twin's eager training step: $mt samples/s"
for p in $precisions; do
  # shellcheck disable=SC2086
  m=$(median ${epoch[$p]})
  echo "  saga train --data, $p: $m samples/s = $(awk -v a="$m" -v b="$mt" 'BEGIN {printf "%.2f", a / b}')x the twin's step"
done
