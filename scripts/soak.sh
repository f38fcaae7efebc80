#!/usr/bin/env bash
# The soak (issues 20 and 35): closed-loop episodes of every planner at 2-6 m/s in four shards (one
# saga eval process each): the paper's clutter with ideal sensors, the dense field, the vio
# profile and the real profile (stereo depth through the depth filter, VIO, latency), the last two
# re-anchored as the ROS node flies. Planners: the three networks, saga-barrier, SAGA through the
# depth check, an exported SAGA through OpenCV (onnx:, made by saga export at the start where this
# build can), Ego-planner, Fast-planner, the expert and the oracle. While a shard runs its
# resident memory is sampled against the episodes it has journalled (rss.csv); afterwards every
# output is searched for NaN and inf. The maps are the benchmark's pillar fields at half length
# (40 m, a 34 m route). Usage:
#   scripts/soak.sh OUT [MAPS_PER_SHARD=25] [THREADS=1]     (25 maps x 10 planners x 5 speeds x 4 = 5,000)
# SOAK_SHARDS="real" (a space-separated subset of: ideal dense vio real) flies only those shards; an
# interrupted shard resumes from its journal, and OUT/summary.md keeps the rows of the shards not flown.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/soak.sh OUT [MAPS_PER_SHARD] [THREADS]}
maps=${2:-25}
threads=${3:-1}
saga=${SAGA:-build/apps/saga/saga}
mkdir -p "$out"
onnx=onnx:$(realpath "$out")/saga.onnx
if ! "$saga" export --model models/saga.pt --onnx "$out/saga.onnx" > "$out/export.txt" 2>&1; then
  echo "soak: no ONNX planner in this soak (saga export failed: $(tail -1 "$out/export.txt"))"
  onnx=saga+oracle
fi
planners=saga,saga-noppe,yopo,saga-barrier,saga+check,$onnx,ego-planner,fast-planner,expert,saga+oracle
if [ "$onnx" = saga+oracle ]; then planners=saga,saga-noppe,yopo,saga-barrier,saga+check,yopo+check,ego-planner,fast-planner,expert,saga+oracle; fi
measured=(--set episode.plan_from=reanchor)
mkdir -p "$out"
summary="$out/summary.md"
if [ ! -s "$summary" ]; then
  printf '| shard | density /m^2 | sensors | episodes | wall s | outcomes | peak RSS MB at each 250 episodes | NaN/inf in outputs |\n|---|---|---|---:|---:|---|---|---:|\n' > "$summary"
fi
shards=${SOAK_SHARDS:-ideal dense vio real}
for s in $shards; do
  case $s in ideal|dense|vio|real) ;; *) echo "soak: unknown shard '$s' in SOAK_SHARDS (expected some of: ideal dense vio real)" >&2; exit 2 ;; esac
done

shard() {  # NAME SEED DENSITY SENSORS [EXTRA --set ...]
  local name=$1 seed=$2 density=$3 sensors=$4 dir="$out/$1"
  shift 4
  local args=(eval --planners "$planners" --speeds 2,3,4,5,6 --episodes "$maps" --seed "$seed" --threads "$threads"
              --out "$dir" --set "pillars.density_per_m2=$density" --set "episode.noise_seed=$seed"
              --set pillars.x_min=-20 --set pillars.x_max=20 --set pillars.start_x=-17 --set pillars.goal_x=17)
  args+=(--set "sensors.profile=$sensors" "$@")
  mkdir -p "$dir"
  local t0=$SECONDS
  "$saga" "${args[@]}" > "$dir/stdout.txt" 2> "$dir/stderr.txt" &
  local pid=$!
  echo "episodes,rss_kb,hwm_kb" > "$dir/rss.csv"
  while kill -0 $pid 2>/dev/null; do
    local rss hwm n=0
    rss=$(awk '/^VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null || true)
    hwm=$(awk '/^VmHWM/ {print $2}' /proc/$pid/status 2>/dev/null || true)
    [ -f "$dir/episodes.partial.jsonl" ] && n=$(($(wc -l < "$dir/episodes.partial.jsonl") - 1))
    [ -n "$rss" ] && echo "$n,$rss,$hwm" >> "$dir/rss.csv"
    sleep 5
  done
  wait $pid || { echo "soak: shard $name failed: $(tail -3 "$dir/stderr.txt")"; return 1; }
  local wall=$((SECONDS - t0))
  grep -v "^| $name |" "$summary" > "$summary.tmp" || true
  python3 - "$dir" "$name" "$density" "$sensors" "$wall" >> "$summary.tmp" <<'PY'
import csv, json, re, sys, collections, pathlib
d, name, density, sensors, wall = sys.argv[1:]
d = pathlib.Path(d)
recs = [json.loads(l) for l in open(d / "episodes.jsonl")]
outcomes = collections.Counter(r["outcome"] for r in recs)
rows = list(csv.DictReader(open(d / "rss.csv")))
marks = []
for k in range(250, len(recs) + 1, 250):
    seen = [int(r["hwm_kb"]) for r in rows if int(r["episodes"]) <= k]
    if seen: marks.append(f"{k}: {max(seen) / 1024:.0f}")
bad = 0
for f in ["episodes.jsonl", "results.csv", "table.md", "stdout.txt"]:
    bad += len(re.findall(r"\b-?(nan|inf)\b", (d / f).read_text(), re.I))
print(f"| {name} | {density} | {sensors} | {len(recs)} | {wall} | "
      + ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items())) + f" | {'; '.join(marks)} | {bad} |")
PY
  mv "$summary.tmp" "$summary"
}

for s in $shards; do
  case $s in
    ideal) shard ideal 20000 0.0625 ideal ;;
    dense) shard dense 30000 0.125 ideal ;;
    vio) shard vio 40000 0.0625 vio "${measured[@]}" ;;
    real) shard real 50000 0.0625 real "${measured[@]}" --set depth_filter.enabled=true ;;
  esac
done
cat "$summary"
