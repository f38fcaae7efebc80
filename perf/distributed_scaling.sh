#!/usr/bin/env bash
# Data-parallel training on one machine, side by side in one run: samples/s of one process with
# 1 and with 2 LibTorch threads against 2 ranks of 1 thread (saga train --nproc 2), and the ranks'
# communication: bytes all-reduced a step and the time a step waits for them after its backward
# pass; and 2 ranks with their own batch-norm statistics (train.sync_batch_norm=false). Each configuration is run REPEAT times in turn; the table gives the medians.
# Usage: perf/distributed_scaling.sh [SAGA] [WORK] [REPEAT]   (docs/performance.md)
set -euo pipefail
saga=${1:-build/apps/saga/saga}
work=${2:-/tmp/saga_dp_bench}
repeat=${3:-3}
mkdir -p "$work"
if [ ! -f "$work/data/manifest.yaml" ]; then
  "$saga" dataset --maps 2 --samples-per-map 400 --seed 5 --out "$work/data" > /dev/null
fi
common=(train --arch saga --data "$work/data" --batch 16 --epochs 2)
declare -A runs=([one_1thread]="--set train.threads=1" [one_2threads]="--set train.threads=2" [two_ranks]="--nproc 2"
  [two_ranks_own_bn]="--nproc 2 --set train.sync_batch_norm=false")
order=(one_1thread one_2threads two_ranks two_ranks_own_bn)
for r in $(seq 1 "$repeat"); do
  for name in "${order[@]}"; do
    rm -rf "$work/run_$name"
    # shellcheck disable=SC2086
    "$saga" "${common[@]}" ${runs[$name]} --out "$work/run_$name" > "$work/$name.$r.out" 2> /dev/null
  done
done
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
echo "| run | samples/s (median of $repeat) | all-reduced a step | waiting a step |"
echo "|---|---:|---:|---:|"
for name in "${order[@]}"; do
  rate=$(for r in $(seq 1 "$repeat"); do sed -n 's/.* steps, \([0-9.e+]*\) samples\/s.*/\1/p' "$work/$name.$r.out"; done | median)
  bytes=$(sed -n 's/.*data-parallel: [0-9]* ranks, \([0-9]*\) bytes.*/\1/p' "$work/$name.1.out")
  wait_ms=""
  [ "${name#two_ranks}" != "$name" ] && wait_ms=$(for r in $(seq 1 "$repeat"); do sed -n 's/.*buckets, \([0-9.e+-]*\) ms a step.*/\1/p' "$work/$name.$r.out"; done | median)
  printf "| %s | %.1f | %s | %s |\n" "$name" "$rate" "${bytes:+$bytes B}" "${wait_ms:+$wait_ms ms}"
done
