#!/usr/bin/env bash
# cmake/check_layers.cmake on a made-up tree: an include of a layer the library links passes, one
# it does not link fails the check and is named; so does a header with no source.
#   tests/repo/layers_check.sh REPO_ROOT WORK_DIR
set -euo pipefail
root=${1:?usage: layers_check.sh REPO_ROOT WORK_DIR}
work=${2:?}
rm -rf "$work"
mkdir -p "$work/src/plan/classical" "$work/include/saga/plan/classical" "$work/include/saga/plan/safety" "$work/include/saga/core"
printf '#pragma once\n' > "$work/include/saga/core/types.hpp"
printf '#pragma once\n' > "$work/include/saga/plan/safety/depth_frame.hpp"
printf '#pragma once\n#include "saga/core/types.hpp"\n' > "$work/include/saga/plan/classical/opt.hpp"
printf '#include "saga/plan/classical/opt.hpp"\n#include "saga/core/types.hpp"\n' > "$work/src/plan/classical/opt.cpp"
printf 'saga_core|core|core|\nsaga_plan_classical|plan/classical|plan/classical,core|plan/classical/opt.cpp\n' > "$work/layers.txt"
check() { cmake -DTABLE="$work/layers.txt" -DROOT="$work" -P "$root/cmake/check_layers.cmake" > "$work/out.txt" 2>&1; }
check || { cat "$work/out.txt"; echo "layers_check: a clean tree failed"; exit 1; }
# A source that includes a layer its library does not link.
printf '#include "saga/plan/safety/depth_frame.hpp"\n' >> "$work/src/plan/classical/opt.cpp"
if check; then echo "layers_check: an include across the layers passed"; exit 1; fi
grep -q "src/plan/classical/opt.cpp (saga_plan_classical) includes saga/plan/safety/depth_frame.hpp" "$work/out.txt" ||
  { cat "$work/out.txt"; echo "layers_check: the failure does not name the file and the header"; exit 1; }
# A header with no source, held to its folder's rule.
printf '#include "saga/core/types.hpp"\n' > "$work/src/plan/classical/opt.cpp"
printf '#pragma once\n#include "saga/plan/safety/depth_frame.hpp"\n' > "$work/include/saga/plan/classical/alone.hpp"
if check; then echo "layers_check: a header-only include across the layers passed"; exit 1; fi
grep -q "alone.hpp (saga_plan_classical)" "$work/out.txt" || { cat "$work/out.txt"; exit 1; }
echo "layers_check: the checker passes a clean tree and names both crossings"
