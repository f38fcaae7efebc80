#!/usr/bin/env bash
# The benchmark against clutter: the default protocol (seeded maps from 1000, every planner on the
# same maps) at several pillar densities, then one table of success and safety by density, speed
# and planner, with each density's clutter (`saga map --stats` over the first five maps).
#
#   scripts/density_sweep.sh OUT [DENSITIES] [PLANNERS] [SPEEDS] [EPISODES]
#   defaults:                     0.03,0.06,0.125  saga,saga-noppe,yopo  2,3,4  50
#
# Each density goes to OUT/density_D (a complete `saga eval` folder); a density whose folder is
# already complete for the same command is not flown again, so an interrupted sweep resumes.
# SAGA=path/to/saga picks the binary (default build/apps/saga/saga).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/density_sweep.sh OUT [DENSITIES] [PLANNERS] [SPEEDS] [EPISODES]}
densities=${2:-0.03,0.06,0.125}
planners=${3:-saga,saga-noppe,yopo}
speeds=${4:-2,3,4}
episodes=${5:-50}
saga=${SAGA:-build/apps/saga/saga}
[ -x "$saga" ] || { echo "density_sweep: no saga binary at '$saga' (run scripts/build.sh)" >&2; exit 1; }
mkdir -p "$out"

table="$out/table.md.tmp"
{
  echo "# Success and safety against pillar density"
  echo
  echo "\`scripts/density_sweep.sh $out $densities $planners $speeds $episodes\`: $episodes seeded maps"
  echo "(seeds 1000..) per speed and density, every planner on the same maps. Clearance: mean distance"
  echo "from random free points at the flight height to the nearest pillar (\`saga map --stats\`, ground"
  echo "left out, first five maps). Success %, then Avg. / Min. Safety (m, over successful flights) per speed."
  echo
  header="| Density (1/m²) | Clearance (m) | Planner |"
  rule="|---:|---:|---|"
  for v in ${speeds//,/ }; do header+=" $v m/s |"; rule+="---:|"; done
  echo "$header"
  echo "$rule"
} > "$table"

for d in ${densities//,/ }; do
  dir="$out/density_$d"
  args=(eval --planners "$planners" --speeds "$speeds" --episodes "$episodes" --seed 1000
        --set "pillars.density_per_m2=$d" --out "$dir")
  if [ -f "$dir/results.csv" ] && [ "$(cat "$dir/command.txt" 2>/dev/null)" = "$saga ${args[*]}" ]; then
    echo "density $d: already flown ($dir)"
  else
    echo "density $d: flying -> $dir"
    "$saga" "${args[@]}" > "$out/density_$d.log"
  fi
  clearance=$(for s in 1000 1001 1002 1003 1004; do
      "$saga" map --seed "$s" --stats --set "pillars.density_per_m2=$d" | sed -n 's/.*ground left out: mean \([0-9.]*\) m.*/\1/p'
    done | awk '{ s += $1; n++ } END { if (n) printf "%.2f", s / n }')
  # results.csv: speed_mps,planner,episodes,successes,success_rate,time_s,length_m,avg_safety_m,min_safety_m,...
  for p in ${planners//,/ }; do
    row="| $d | $clearance | $p |"
    for v in ${speeds//,/ }; do
      cell=$(awk -F, -v p="$p" -v v="$v" 'NR > 1 && $2 == p && $1 + 0 == v + 0 {
          if ($4 > 0) printf "%.0f%% · %.2f / %.2f", 100 * $5, $8, $9; else printf "%.0f%%", 100 * $5 }' "$dir/results.csv")
      row+=" ${cell:-n/a} |"
    done
    echo "$row" >> "$table"
  done
done
mv "$table" "$out/table.md"
echo "-> $out/table.md"
cat "$out/table.md"
