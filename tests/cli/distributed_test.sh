#!/usr/bin/env bash
# saga train's data-parallel runs as a user starts them, on 127.0.0.1: --nproc 2 against one
# process (the same losses, the same weights within rounding), twice (the same weights bit for
# bit), a rank that never joins, a rank killed half way and --resume, and the refusals.
# Usage: distributed_test.sh SAGA_EXECUTABLE WORK_DIR
set -euo pipefail
saga=$1
work=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "$0")/common.sh"  # fail, refused
small=(--set dataset.map_size_x_m=20 --set dataset.map_size_y_m=20 --set dataset.pose_margin_m=3)
"$saga" dataset --maps 2 --samples-per-map 40 --seed 3 --out "$work/data" "${small[@]}" > /dev/null 2>&1 || fail "dataset"

# 72 training samples, batch 8: 9 steps an epoch. One process with 1 thread and with 2 (which
# sums in another order: the spread rounding alone makes), and 2 ranks.
train=(train --arch saga --data "$work/data" --batch 8 --epochs 1)
"$saga" "${train[@]}" --set train.threads=1 --out "$work/one" > "$work/one.out" 2> "$work/one.err" || fail "one process: $(cat "$work/one.err")"
"$saga" "${train[@]}" --set train.threads=2 --out "$work/one_t2" > /dev/null 2>&1 || fail "one process, 2 threads"
"$saga" "${train[@]}" --nproc 2 --out "$work/two" > "$work/two.out" 2> "$work/two.err" || fail "--nproc 2: $(cat "$work/two.err")"
grep -q "data-parallel: 2 ranks" "$work/two.out" || fail "no data-parallel figures: $(cat "$work/two.out")"
[ "$(grep -c "model ->" "$work/two.out")" = 1 ] || fail "more than rank 0 printed the summary: $(cat "$work/two.out")"
grep -q "^world_size: 2" "$work/two/manifest.yaml" || fail "the manifest does not say 2 ranks"
# The log's losses (each row: both ranks' samples summed) agree to 2e-4 (measured: 2e-5; the
# thread count alone moves them by up to 2.4e-4).
python3 - "$work/one/log.csv" "$work/two/log.csv" <<'EOF2' || fail "the logs differ"
import csv, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
assert len(a) == len(b), (len(a), len(b))
for x, y in zip(a, b):
    assert (x["epoch"], x["step"], x["split"], x["samples"]) == (y["epoch"], y["step"], y["split"], y["samples"]), (x, y)
    for k in ("loss", "traj", "score", "safety", "goal"):
        u, v = float(x[k]), float(y[k])
        assert abs(u - v) <= 2e-4 * max(1.0, abs(u)), (x["step"], x["split"], k, u, v)
print(len(a), "log rows agree")
EOF2
# The weights: Adam moves every weight by up to the learning rate a step however small its
# gradient, so rounding-level gradients move some weights apart, more with every step. 2 ranks
# must stay within twice the spread of 1 thread against 2 (the 99th percentile of |a - b|;
# measured 3.7e-6 against 1.3e-5; a 7% other learning rate: 3e-4).
spread=$(python3 "$here/model_weights.py" close "$work/one/model.pt" "$work/one_t2/model.pt" 1 | sed 's/.*99th percentile \([^,]*\),.*/\1/')
bound=$(python3 -c "print(max(2 * $spread, 1e-7))")
python3 "$here/model_weights.py" close "$work/one/model.pt" "$work/two/model.pt" "$bound" || fail "2 ranks' weights are not 1 process's"
"$saga" "${train[@]}" --nproc 2 --out "$work/two_again" > /dev/null 2>&1 || fail "--nproc 2 again"
python3 "$here/model_weights.py" same "$work/two/model.pt" "$work/two_again/model.pt" || fail "two runs of 2 ranks differ"

# A rank that never joins: rank 0 alone ends within its timeout, naming the ranks that came.
start=$(date +%s)
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
if "$saga" "${train[@]}" --world-size 2 --rank 0 --master "127.0.0.1:$port" --dist-timeout 3 --out "$work/alone" \
    > /dev/null 2> "$work/err"; then
  fail "rank 0 of 2 ran without rank 1"
fi
[ $(( $(date +%s) - start )) -lt 30 ] || fail "the missing rank was not noticed within the timeout"
grep -q "1 of 2 ranks arrived within 3 s" "$work/err" || fail "unexpected message: $(cat "$work/err")"
[ ! -e "$work/alone" ] || fail "a run that never started left a folder"

# A rank killed half way: every rank ends with an error, the checkpoint stays, --resume finishes
# it with the weights of an uninterrupted run of 2 ranks.
long=(train --arch saga --data "$work/data" --batch 8 --epochs 6 --dist-timeout 5 --set train.checkpoint_every_steps=9)
"$saga" "${long[@]}" --nproc 2 --out "$work/full" > /dev/null 2>&1 || fail "uninterrupted run"
"$saga" "${long[@]}" --nproc 2 --out "$work/cut" > /dev/null 2> "$work/cut.err" &
launcher=$!
for _ in $(seq 1 600); do
  [ -f "$work/cut/checkpoint.pt" ] && break
  sleep 0.1
done
[ -f "$work/cut/checkpoint.pt" ] || fail "no checkpoint to resume from"
pkill -KILL -f -- "--out $work/cut .*--rank 1 " || fail "rank 1 not found"
if wait $launcher; then fail "the run went on without rank 1"; fi
grep -q "rank 1 was killed" "$work/cut.err" || fail "the launcher did not name rank 1: $(cat "$work/cut.err")"
grep -q "rank 0 of 2: .* failed" "$work/cut.err" || fail "rank 0 did not end with an error: $(cat "$work/cut.err")"
[ ! -f "$work/cut/model.pt" ] || fail "a model file was written by a broken run"
"$saga" "${long[@]}" --nproc 2 --out "$work/cut" --resume > /dev/null 2> "$work/resume.err" || fail "resume: $(cat "$work/resume.err")"
python3 "$here/model_weights.py" same "$work/full/model.pt" "$work/cut/model.pt" || fail "the resumed run differs from the whole one"

# A step budget on 2 ranks: every rank stops at the same checkpoint, the launcher exits 75 with the
# user's own command to continue; run until it exits 0, the weights of the uninterrupted run.
rc=0
"$saga" "${long[@]}" --nproc 2 --out "$work/budget" --max-steps 20 > "$work/budget.out" 2> "$work/err" || rc=$?
[ "$rc" -eq 75 ] || fail "--nproc --max-steps: exit code $rc, expected 75: $(cat "$work/err")"
grep -q -- "--nproc 2 --out $work/budget --max-steps 20 --resume" "$work/budget.out" || fail "the command to continue: $(cat "$work/budget.out")"
resume_until_done "${long[@]}" --nproc 2 --out "$work/budget" --max-steps 20 --resume
python3 "$here/model_weights.py" same "$work/full/model.pt" "$work/budget/model.pt" || fail "the budgeted run differs from the whole one"
if "$saga" "${long[@]}" --nproc 2 --out "$work/timed" --max-minutes 5 > /dev/null 2> "$work/err"; then fail "--max-minutes on 2 ranks"; fi
grep -q -- "--max-minutes is not for a data-parallel run" "$work/err" || fail "unexpected message: $(cat "$work/err")"

# Refusals, by name.
if "$saga" train --arch saga --data "$work/data" --batch 7 --nproc 2 --out "$work/odd" > /dev/null 2> "$work/err"; then fail "batch 7 on 2 ranks"; fi
grep -q "must be a multiple of --world-size (2)" "$work/err" || fail "unexpected message: $(cat "$work/err")"
if "$saga" "${train[@]}" --nproc 2 --world-size 2 --out "$work/both" > /dev/null 2> "$work/err"; then fail "--nproc with --world-size"; fi
grep -q "without --world-size" "$work/err" || fail "unexpected message: $(cat "$work/err")"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$saga" "${train[@]}" --world-size 2 --rank 0 --master "127.0.0.1:$port" --out "$work/mixed" \
  > /dev/null 2> "$work/mixed0.err" &
r0=$!
if "$saga" "${train[@]}" --world-size 2 --rank 1 --master "127.0.0.1:$port" --out "$work/mixed" \
    --set train.learning_rate=3e-4 > /dev/null 2> "$work/mixed1.err"; then
  fail "rank 1 of another learning rate was accepted"
fi
if wait $r0; then fail "rank 0 trained beside a rank of another configuration"; fi
grep -q "has another configuration" "$work/mixed1.err" || fail "unexpected message: $(cat "$work/mixed1.err")"
grep -q "learning_rate" "$work/mixed0.err" || fail "rank 0 did not name the difference: $(cat "$work/mixed0.err")"
echo "distributed_test: all passed"
