#!/usr/bin/env bash
# Runs every libFuzzer target (fuzz/) under ASan and UBSan for SECONDS each (default 60), on its
# seed corpus fuzz/corpus/NAME plus the inputs found so far (build-asan/fuzz-work/NAME), and
# prints executions, corpus size and findings per target. Findings (crash-*, leak-*, timeout-*,
# oom-*) are written to build-asan/fuzz-findings/NAME/ and make the script exit 1.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 600   or   scripts/fuzz.sh 30 pcd ply
#   FUZZ_JOBS=2 scripts/fuzz.sh 600           two targets at a time
#   FUZZ_MERGE=1 scripts/fuzz.sh 600          afterwards, repack what was found into fuzz/corpus-merged.tar.xz
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
all=(pcd ply map_yaml config depth_png episodes onnx model_file checkpoint dataset_manifest train_config)
targets=("${@:-${all[@]}}")
[ -x build-asan/fuzz/fuzz_pcd ] || scripts/sanitize.sh build
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:halt_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
out=build-asan/fuzz-logs
mkdir -p "$out"

# The corpora found so far (libFuzzer -merge=1 of earlier runs) are kept packed in one archive,
# so that thousands of small files stay out of the tree; each work corpus starts from them.
for t in "${targets[@]}"; do
  if [ ! -d build-asan/fuzz-work/$t ] && tar -tJf fuzz/corpus-merged.tar.xz "./$t/" > /dev/null 2>&1; then
    mkdir -p build-asan/fuzz-work
    tar -C build-asan/fuzz-work -xJf fuzz/corpus-merged.tar.xz "./$t"
  fi
done

# Seeds that are made, not committed: the shipped model file (2 MB) for model_file, and a
# checkpoint that fuzz_checkpoint writes at start-up (7 MB).
mkdir -p build-asan/fuzz-seeds/model_file build-asan/fuzz-seeds/checkpoint
cp -f models/saga.pt build-asan/fuzz-seeds/model_file/saga.pt 2>/dev/null || true

run_one() {
  local t=$1 seconds=$2
  local bin=build-asan/fuzz/fuzz_$t work=build-asan/fuzz-work/$t found=build-asan/fuzz-findings/$t
  local scratch=build-asan/fuzz-scratch/$t
  mkdir -p "$work" "$found" "$scratch"
  # Seed folders that exist: git keeps no empty folder, and libFuzzer exits on a missing one
  # (model_file and checkpoint have no committed seeds; theirs are made above).
  local seeds=()
  [ -d fuzz/corpus/$t ] && seeds+=(fuzz/corpus/$t)
  [ -d build-asan/fuzz-seeds/$t ] && seeds+=(build-asan/fuzz-seeds/$t)
  local max_len=65536
  case $t in model_file|checkpoint) max_len=4000000 ;; esac
  (cd "$found" && TMPDIR=$OLDPWD/$scratch SAGA_FUZZ_SEED_DIR=$OLDPWD/build-asan/fuzz-seeds/$t "$OLDPWD/$bin" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=3072 \
      -max_len=$max_len -print_final_stats=1 "$OLDPWD/$work" "${seeds[@]/#/$OLDPWD/}") > "$out/$t.log" 2>&1 || true
  local execs corpus findings
  execs=$(grep -m1 'stat::number_of_executed_units' "$out/$t.log" | awk '{print $2}')
  corpus=$(find "$work" -type f | wc -l)
  findings=$(find "$found" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  printf '%-18s %6ss %12s execs %7s inputs %3s findings\n' "$t" "$seconds" "${execs:-?}" "$corpus" "$findings"
  # A target that did not run is a failure, not a clean result.
  [ -n "$execs" ] || echo "$t: did not run (see $out/$t.log)" >> "$out/not_run.txt"
}
export -f run_one
export out

rm -f "$out/not_run.txt"
printf '%-18s %7s %18s %14s %12s\n' target time executions corpus findings >&2
printf '%s\n' "${targets[@]}" | xargs -P "${FUZZ_JOBS:-1}" -I{} bash -c 'run_one {} '"$seconds" | tee "$out/summary.txt"

if [ "${FUZZ_MERGE:-0}" = 1 ]; then
  merged=build-asan/fuzz-merged
  rm -rf "$merged"
  for t in "${all[@]}"; do
    mkdir -p "$merged/$t"
    [ -d build-asan/fuzz-work/$t ] || continue
    [ "$t" = model_file ] || [ "$t" = checkpoint ] && continue  # megabyte archives: not kept
    build-asan/fuzz/fuzz_$t -merge=1 -max_len=65536 "$merged/$t" build-asan/fuzz-work/$t > "$out/$t.merge.log" 2>&1 || true
  done
  tar -C "$merged" -cJf fuzz/corpus-merged.tar.xz .
fi
if [ -f "$out/not_run.txt" ]; then
  cat "$out/not_run.txt" >&2
  echo "fuzz: a target did not run" >&2
  exit 1
fi
if grep -q ' [1-9][0-9]* findings' "$out/summary.txt"; then
  echo "fuzz: findings under build-asan/fuzz-findings/ (logs in $out/)"
  exit 1
fi
