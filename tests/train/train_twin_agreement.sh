#!/usr/bin/env bash
# One training step of the C++ trainer against the PyTorch twin (perf/pytorch/saga_cost.py and
# saga_twin.py) for every shipped model: train_step_dump writes a batch and the C++ loss, J and
# gradients in float64, check_train_agreement.py recomputes them.
#   train_twin_agreement.sh TRAIN_STEP_DUMP REPO_DIR WORK_DIR
# Exit 77 (CTest: skipped) only when no python3 with torch is installed.
set -euo pipefail
dump=$1 repo=$2 work=$3
py=$("$repo/perf/pytorch/find_python.sh") || { echo "train_twin_agreement: no python3 with torch and yaml; skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
for m in saga saga-noppe yopo; do
  "$dump" "$repo/models/$m.pt" "$work/$m"
  "$py" "$repo/perf/pytorch/check_train_agreement.py" "$repo/models/$m.pt" "$work/$m" 1e-5
done
