#!/usr/bin/env bash
# Bad input as a hostile but realistic user gives it: each must end in a
# clear error naming what was wrong (never a signal, a hang, a backtrace or "unexpected error"),
# or, where the input is valid (an empty shard), in complete outputs. Then a saga eval killed by
# kill -9 and run again must end with the results of an uninterrupted run.
# Usage: hostile_test.sh SAGA_EXECUTABLE MODELS_DIR WORK_DIR
set -uo pipefail
saga=$1
models=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "$0")/common.sh"  # fail, refused
ok() {
  timeout 300 "$saga" "$@" > "$work/out" 2> "$work/err" || fail "saga $* failed ($?): $(tail -c 600 "$work/err")"
}
json_ok() {  # the file parses as strict JSON (no NaN, no inf)
  python3 -c 'import json,sys; json.load(open(sys.argv[1]), parse_constant=lambda c: sys.exit("non-finite "+c))' "$1" \
    || fail "$1 is not strict JSON: $(head -c 400 "$1")"
}

# --- 1. Parse errors, CLI11's included: one line, "saga: error: ...", exit 2 ----------------------
one_form() {  # one_form EXPECTED ARGS...
  local expected=$1
  shift
  "$saga" "$@" > "$work/out" 2> "$work/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "saga $*: exit $rc, not 2: $(cat "$work/err")"
  [ "$(wc -l < "$work/err")" -eq 1 ] || fail "saga $*: not one line: $(cat "$work/err")"
  grep -q "^saga: error: " "$work/err" || fail "saga $*: no 'saga: error:' prefix: $(cat "$work/err")"
  grep -qF -- "$expected" "$work/err" || fail "saga $*: expected '$expected' in: $(cat "$work/err")"
}
one_form "'frobnicate' is not a saga subcommand" frobnicate
one_form "did you mean 'eval'" evl --out "$work/x"
one_form "A subcommand is required"
one_form "--episodes: Value 0 not in range" eval --episodes 0 --out "$work/x"
one_form "--nosuch" eval --nosuch
one_form "max_speed_mps (the tested speed): 0 is out of range" eval --planners expert --speeds 0 --episodes 1 --out "$work/x"
one_form "did you mean 'saga'" eval --models-dir "$models" --planners sagaa --speeds 2 --episodes 1 --out "$work/x"
one_form "a seed is a whole number >= 0, got '-1'" eval --planners expert --seed -1 --episodes 1 --out "$work/x"
one_form "a seed is a whole number >= 0" map --generator pillars --seed -5 --out "$work/x.yaml"
one_form "--speeds names '2' twice" eval --planners expert --speeds 2,2 --episodes 1 --out "$work/x"
one_form "--planners names 'expert' twice" eval --planners expert,expert --speeds 2 --episodes 1 --out "$work/x"
for bad in 1/2x 1/2/3 -1/2 2/2 0/0 a/b 1; do
  one_form "--shard" eval --planners expert --speeds 2 --episodes 1 --shard "$bad" --out "$work/x"
done
mkfifo "$work/config.fifo"
refused "is a FIFO, not a regular file" map --generator pillars --seed 1 --out "$work/m.yaml" --config "$work/config.fifo"
refused "is a device, not a regular file" score --model /dev/zero
"$saga" --help > /dev/null 2>&1 || fail "saga --help should exit 0"
# Model names found from any folder (without --models-dir: $SAGA_MODELS_DIR, ./models, the models
# saga was built with); a $SAGA_MODELS_DIR without them is named in the error.
mkdir -p "$work/elsewhere"
(cd "$work/elsewhere" && "$saga" eval --planners saga --speeds 2 --episodes 1 --threads 1 --out anywhere > /dev/null 2> err) ||
  fail "saga eval from another folder: $(cat "$work/elsewhere/err")"
(cd "$work/elsewhere" && SAGA_MODELS_DIR="$models" "$saga" eval --planners yopo --speeds 2 --episodes 1 --threads 1 --out env > /dev/null 2> err) ||
  fail "saga eval with SAGA_MODELS_DIR: $(cat "$work/elsewhere/err")"
SAGA_MODELS_DIR="$work/no-models" one_form "$work/no-models/saga.pt" eval --planners saga --speeds 2 --episodes 1 --out "$work/x"

# --- 2. Empty work: more shards than episodes, then a merge with an empty shard ---------------
eval_small=(eval --models-dir "$models" --planners saga --speeds 2 --episodes 1 --threads 1)
ok "${eval_small[@]}" --shard 3/4 --out "$work/empty"
for f in episodes.jsonl results.csv table.md success_rate.png command.txt config.yaml; do
  [ -f "$work/empty/$f" ] || fail "an empty shard did not write $f"
done
[ ! -s "$work/empty/episodes.jsonl" ] || fail "an empty shard wrote episodes"
grep -q "No episodes" "$work/empty/table.md" || fail "empty table: $(cat "$work/empty/table.md")"
ok "${eval_small[@]}" --shard 0/4 --out "$work/full"
ok eval merge --out "$work/merged" "$work/empty" "$work/full"
[ "$(wc -l < "$work/merged/episodes.jsonl")" = 1 ] || fail "merge of an empty and a full shard"
ok eval merge --out "$work/merged_empty" "$work/empty"
[ -f "$work/merged_empty/success_rate.png" ] || fail "merge of an empty shard wrote no figure"

# --- 3. Values that divide or never end --------------------------------------------------------
refused "not in range" demo --speed 0.01 --out "$work/demo"
refused "episode.max_speed_mps (the tested speed): 0.01 is out of range [0.5, 20]" \
  eval --models-dir "$models" --planners saga --speeds 0.01 --episodes 1 --out "$work/slow"
refused "not in range" eval --models-dir "$models" --planners saga --episodes -3 --out "$work/neg"
# A name whose bytes are not UTF-8 (a model file so named): refused, not a raw JSON error.
refused "planner 1 is not UTF-8 text" eval --models-dir "$models" --planners "$(printf 'a\xffb')" --episodes 1 --out "$work/utf"
refused "train.log_every_steps: 0 is out of range" train --data "$work/none" --out "$work/run" --set train.log_every_steps=0
refused "not in range" train --data "$work/none" --out "$work/run" --epochs -1
refused "not in range" train --data "$work/none" --out "$work/run" --batch 0
# Data-parallel membership: refused by name before anything starts.
refused "not in range" train --data "$work/none" --out "$work/run" --world-size 0
refused "--rank must be in 0..1" train --data "$work/none" --out "$work/run" --world-size 2 --rank 5
refused "--master must be HOST:PORT" train --data "$work/none" --out "$work/run" --world-size 2 --master nohost
refused "port must be a number in 1..65535" train --data "$work/none" --out "$work/run" --world-size 2 --master h:99999
refused "--dist-timeout (the seconds a rank waits for the others) must be in (0, 86400]" train --data "$work/none" --out "$work/run" --world-size 2 --dist-timeout nan
refused "--dist-timeout (the seconds a rank waits for the others) must be in (0, 86400]" train --data "$work/none" --out "$work/run" --world-size 2 --dist-timeout -1
refused "not in range" train --data "$work/none" --out "$work/run" --nproc 0
refused "without --world-size" train --data "$work/none" --out "$work/run" --nproc 2 --world-size 2
refused "asks for" map --generator pillars --seed 1 --out "$work/m.yaml" --set pillars.density_per_m2=1e30
refused "asks for" map --generator pillars --seed 1 --out "$work/m.yaml" --set pillars.surround_m=100000
refused "is not a finite number" map --generator pillars --seed 1 --out "$work/m.yaml" --set pillars.density_per_m2=.nan
refused "not in range" render --map "$work/none.pcd" --pose 0,0,1,0 --out "$work/d.png" --voxel 0
# The sensor models, the depth filter, the training bank and augmentation (issues 27, 29, 35):
# each value out of its range refused by its key, before a flight or a map is made.
demo_ego=(demo --planner ego-planner --speed 2 --out "$work/sensed")
refused "sensors.profile must be ideal, d435, vio, latency or real, got 'stereo'" "${demo_ego[@]}" --set sensors.profile=stereo
refused "sensors.depth must be profile, on or off" "${demo_ego[@]}" --set sensors.depth=maybe
refused "sensors.vio.rate_hz must be in [1, 10000] Hz" "${demo_ego[@]}" --set sensors.vio.rate_hz=0
refused "sensors.vio.position_sigma_m: nan is not a finite number" "${demo_ego[@]}" --set sensors.vio.position_sigma_m=.nan
refused "sensors.latency_model.drop_probability must be in [0, 0.9]" "${demo_ego[@]}" --set sensors.latency_model.drop_probability=1.5
refused "sensors.latency_model.exposure_to_plan_s must be in [0, 1] s" "${demo_ego[@]}" --set sensors.latency_model.exposure_to_plan_s=1e9
refused "camera.stereo.baseline_m must be in [0.001, 1] m" "${demo_ego[@]}" --set camera.stereo.baseline_m=0
refused "depth_filter.min_support must be in [1, 8]" "${demo_ego[@]}" --set depth_filter.min_support=9
refused "depth_filter.tolerance must be in [0.001, 10]" "${demo_ego[@]}" --set depth_filter.tolerance=-1
[ ! -e "$work/sensed" ] || fail "a refused demo wrote $work/sensed"
refused "augment.stereo_share must be in [0, 1]" train --out "$work/bankrun" --epochs 1 --set augment.stereo_share=2
refused "bank.maps_per_epoch (500) exceeds bank.train_maps (200)" train --out "$work/bankrun" --epochs 1 --set bank.maps_per_epoch=500
refused "bank.train_maps: 0 is out of range" train --out "$work/bankrun" --epochs 1 --set bank.train_maps=0
refused "would repeat each sample more than 4 times" train --out "$work/bankrun" --epochs 1 --set bank.samples_per_epoch=100000000
[ ! -e "$work/bankrun" ] || fail "a refused training run wrote $work/bankrun"

# --- 4. Config typos ---------------------------------------------------------------------------
refused "unknown section 'camrea'" map --generator pillars --seed 1 --out "$work/m.yaml" --set camrea.width=3
printf 'pilars:\n  density_per_m2: 0.1\n' > "$work/typo.yaml"
refused "unknown section 'pilars'" map --generator pillars --seed 1 --out "$work/m.yaml" --config "$work/typo.yaml"
refused "is a folder" map --generator pillars --seed 1 --out "$work/m.yaml" --config "$work"
refused "unknown key 'widht'" render --map "$work/none.yaml" --pose 0,0,1,0 --out "$work/d.png" --set camera.widht=3
rm -f "$work/m.yaml"
# Every section checked at load, whichever subcommand runs (saga map reads no camera section).
refused "unknown key 'widht'" map --generator pillars --seed 1 --out "$work/m.yaml" --set camera.widht=3
refused "guide.lookahead_m" map --generator pillars --seed 1 --out "$work/m.yaml" --set guide.lookahead_m=-1
[ ! -e "$work/m.yaml" ] || fail "a refused saga map wrote $work/m.yaml"
printf 'pillars:\n  density_per_m2: 0.1\n  density_per_m2: 0.2\n' > "$work/dup.yaml"
refused "key 'pillars.density_per_m2' is given twice" map --generator pillars --seed 1 --out "$work/m.yaml" --config "$work/dup.yaml"
refused "is given twice" map --generator pillars --seed 1 --out "$work/m.yaml" --set 'pillars={density_per_m2: 0.1, density_per_m2: 0.2}'

# --- 5. Output paths ---------------------------------------------------------------------------
refused "give --out" map --generator pillars --seed 1 --out ""
refused "--out DIR is required" eval --models-dir "$models" --planners saga --episodes 1 --out ""
mkfifo "$work/fifo.yaml"
refused "fifo.yaml" map --generator pillars --seed 1 --out "$work/fifo.yaml"
[ -p "$work/fifo.yaml" ] || fail "the FIFO was replaced"
mkdir -p "$work/adir.yaml"
refused "adir.yaml" map --generator pillars --seed 1 --out "$work/adir.yaml"
touch "$work/afile"
refused "afile" "${eval_small[@]}" --out "$work/afile/sub"
# Replay pages: which episodes, checked before any flight; a page where a folder is.
for spec in fail "1,,2" -3 2x 99999999999; do
  refused "--replay takes failures, all or episode numbers" "${eval_small[@]}" --out "$work/replay_bad" --replay "$spec"
done
[ ! -f "$work/replay_bad/episodes.jsonl" ] || fail "a bad --replay flew the benchmark first"
# --out holding another evaluation's results: refused unless --force, which leaves nothing stale.
ok eval --planners expert --speeds 2,3 --episodes 1 --seed 5 --out "$work/reuse"
[ -f "$work/reuse/trajectories_3.png" ] || fail "the first evaluation wrote no trajectories_3.png"
refused "holds the results of another evaluation" eval --planners expert --speeds 2 --episodes 1 --seed 6 --out "$work/reuse"
grep -q "seed=5" "$work/reuse/identity.txt" || fail "a refused evaluation changed the other's results"
ok eval --planners expert --speeds 2,3 --episodes 1 --seed 5 --out "$work/reuse"   # the same one again: allowed
ok eval --planners expert --speeds 2 --episodes 1 --seed 6 --out "$work/reuse" --force
grep -q "seed=6" "$work/reuse/identity.txt" || fail "--force did not replace the results"
[ ! -e "$work/reuse/trajectories_3.png" ] || fail "--force left the other evaluation's trajectories_3.png"
# saga eval merge refuses records edited after the flight: a planner renamed, a map seed changed.
cp -r "$work/reuse" "$work/tampered_planner" && cp -r "$work/reuse" "$work/tampered_seed"
sed -i 's/"planner":"expert"/"planner":"ego-planner"/' "$work/tampered_planner/episodes.jsonl"
sed -i 's/"map_seed":6,/"map_seed":7,/' "$work/tampered_seed/episodes.jsonl"
refused "planner 'ego-planner' is not one the shard flew" eval merge --out "$work/merged_tampered" "$work/tampered_planner"
refused "names map seed 7, but the shard flies seed 6" eval merge --out "$work/merged_tampered" "$work/tampered_seed"
[ ! -e "$work/merged_tampered" ] || fail "a refused merge wrote $work/merged_tampered"
ok eval merge --out "$work/merged_reuse" "$work/reuse"
mkdir -p "$work/apage.html"
refused "apage.html" demo --planner ego-planner --speed 4 --out "$work/demo_replay" --replay "$work/apage.html"

# --- 6. Invalid output: strict JSON, architectures named truthfully ----------------------------
ok map --generator pillars --seed 7 --out "$work/a.yaml"
ok render --map "$work/a.yaml" --pose -35,0,1.5,0 --out "$work/d.png"
ok plan --model "$models/saga.pt" --depth "$work/d.png" --goal 10,0,0 --state 1e300,0,0,0,0,1e300
cp "$work/out" "$work/plan.json"
json_ok "$work/plan.json"
ok plan --model "$models/saga.pt" --depth "$work/d.png" --goal 10,0,0 --as-flown
cp "$work/out" "$work/plan_flown.json"
json_ok "$work/plan_flown.json"
mkdir -p "$work/models"
cp "$models/saga.pt" "$work/models/yopo.pt"
refused "holds a saga network, not yopo" eval --models-dir "$work/models" --planners yopo --speeds 2 --episodes 1 --out "$work/x"

# --- 7. Raw errors: broken files of every kind -------------------------------------------------
head -c 100000 "$models/saga.pt" > "$work/truncated.pt"
refused "truncated.pt" plan --model "$work/truncated.pt" --depth "$work/d.png" --goal 10,0,0
printf 'not a png' > "$work/bad.png"
refused "bad.png" plan --model "$models/saga.pt" --depth "$work/bad.png" --goal 10,0,0
# A PNG header that claims 100000 x 100000 pixels (the rest is missing).
python3 -c '
import struct, sys, zlib
ihdr = struct.pack(">IIBBBBB", 100000, 100000, 16, 0, 0, 0, 0)
chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b""))' "$work/huge.png"
refused "huge.png" plan --model "$models/saga.pt" --depth "$work/huge.png" --goal 10,0,0
printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 0\n1e30 1e30 1e30\n' > "$work/far.pcd"
refused "use a coarser voxel size" render --map "$work/far.pcd" --pose 0,0,1,0 --out "$work/d2.png"

# --- A run killed by kill -9 and run again ends with the results of an uninterrupted run -------
resume=(eval --models-dir "$models" --planners saga,saga+check --speeds 2,3 --episodes 4 --seed 500 --threads 1)
ok "${resume[@]}" --out "$work/straight"
timeout 600 "$saga" "${resume[@]}" --out "$work/killed" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do  # until three episodes are journalled
  [ -f "$work/killed/episodes.partial.jsonl" ] && [ "$(wc -l < "$work/killed/episodes.partial.jsonl")" -ge 4 ] && break
  sleep 0.1
done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
held=$(($(wc -l < "$work/killed/episodes.partial.jsonl") - 1))
[ "$held" -ge 1 ] && [ "$held" -lt 16 ] || fail "the journal held $held episodes when killed"
ok "${resume[@]}" --out "$work/killed"
grep -q "resuming" "$work/err" || fail "the second run did not resume: $(cat "$work/err")"
[ ! -f "$work/killed/episodes.partial.jsonl" ] || fail "the journal was left behind"
cmp -s "$work/straight/table.md" "$work/killed/table.md" || {
  # Latency and wall time differ between runs; every flight must not.
  python3 - "$work/straight/episodes.jsonl" "$work/killed/episodes.jsonl" <<'PY' || fail "resumed results differ"
import json, sys
a, b = ([json.loads(l) for l in open(p)] for p in sys.argv[1:3])
drop = lambda r: {k: v for k, v in r.items() if k not in ("wall_s", "latency_ms")}
sys.exit(0 if [drop(r) for r in a] == [drop(r) for r in b] else "episodes differ")
PY
}
# A journal of another command is refused, not mixed in.
mkdir -p "$work/other"
printf '{"saga_eval_journal":1,"identity":"something else"}\n' > "$work/other/episodes.partial.jsonl"
refused "journal of another evaluation" "${resume[@]}" --out "$work/other"
echo "hostile input: all refused by name; resume after kill -9 gave the same results"
