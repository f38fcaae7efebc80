#!/usr/bin/env bash
# A newcomer's walk: the README's commands run as a user runs them, from a folder outside the
# repository, first against the build tree (its saga, its Python package), then against an
# install of this build (cmake --install into a private prefix, nothing of the source tree on the
# way: the models from PREFIX/share/saga/models, the package from the prefix's dist-packages).
# Each step must succeed and write what the README says it writes.
# Usage: newcomer_test.sh BUILD_DIR WORK_DIR WITH_TORCH(ON|OFF)
set -uo pipefail
build=$1
work=$2
with_torch=$3
rm -rf "$work"
mkdir -p "$work"
fail() { echo "newcomer: $*" >&2; exit 1; }
# The walks' folders outside the repository (the build folder is often inside it).
outside=$(mktemp -d "${TMPDIR:-/tmp}/saga_newcomer.XXXXXX") || fail "no temporary folder"
trap 'rm -rf "$outside"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" 2>&1 || fail "cmake --install failed: $(tail -5 "$work/install.log")"

walk() {  # walk LABEL SAGA PYTHONPATH MODELS_DIR
  local label=$1 saga=$2 pypath=$3 models=$4
  local d="$outside/$label"
  mkdir -p "$d"
  cd "$d" || fail "no folder $d"
  step() {
    timeout 600 "$@" > out.txt 2> err.txt || fail "($label) '$*' failed ($?): $(tail -c 600 err.txt)"
  }
  step "$saga" --help
  step "$saga" demo
  [ -s out/demo/demo.png ] || fail "($label) saga demo wrote no out/demo/demo.png"
  step "$saga" map --generator pillars --seed 7 --out map.yaml --png map.png
  [ -s map.yaml ] && [ -s map.png ] || fail "($label) saga map wrote no map.yaml and map.png"
  step "$saga" render --map map.yaml --pose -35,7.63,1.5,0 --out depth.png
  [ -s depth.png ] || fail "($label) saga render wrote no depth.png"
  if [ "$with_torch" = ON ]; then
    step "$saga" plan --model saga --depth depth.png --state 2,0,0,0,0,0 --goal 20,0,0   # a name, found as eval finds it
    grep -q "chosen" out.txt || fail "($label) saga plan printed no chosen candidate: $(head -c 400 out.txt)"
    step "$saga" eval --planners saga,saga+check,ego-planner --speeds 2 --episodes 1 --out results
  else
    step "$saga" eval --planners ego-planner,fast-planner --speeds 2 --episodes 1 --out results
  fi
  for f in table.md results.csv success_rate.png min_safety.png episodes.jsonl; do
    [ -s "results/$f" ] || fail "($label) saga eval wrote no results/$f"
  done
  # The models flown are the ones this walk is about (the install's own, not the source tree's).
  grep -q "^models-dir=$models\$" results/identity.txt ||
    fail "($label) saga eval flew the models of $(grep '^models-dir=' results/identity.txt), not $models"
  if [ -n "$pypath" ]; then
    local planner=ego-planner
    [ "$with_torch" = ON ] && planner=saga
    step env PYTHONPATH="$pypath" /usr/bin/python3 -c "import saga; m = saga.Map.generate('pillars', seed=7); \
d = saga.Camera().render(m, (*m.start, 0.0)); print(saga.Planner('$planner', speed=4).plan(d, goal=m.goal - m.start))"
    grep -q "PlanResult(status=ok" out.txt || fail "($label) the README's Python line printed: $(head -c 400 out.txt)"
  fi
  echo "newcomer ($label): every README command ran from $d"
}

build_py=""
[ -d "$build/python/saga" ] && ls "$build"/python/saga/_saga*.so > /dev/null 2>&1 && build_py="$build/python"
walk build-tree "$build/apps/saga/saga" "$build_py" "$(cd "$(dirname "$0")/../.." && pwd)/models"
install_py=""
module=$(find "$work/prefix" -name '_saga*.so' | head -1)
[ -n "$module" ] && install_py=$(dirname "$(dirname "$module")")
[ -x "$work/prefix/bin/saga" ] || fail "the install has no bin/saga"
walk install "$work/prefix/bin/saga" "$install_py" "$work/prefix/share/saga/models"
