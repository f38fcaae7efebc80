#!/usr/bin/env bash
# The C++ networks against the PyTorch twin (saga.torch, python/saga/torch.py) for every shipped model:
# twin_dump writes inputs and C++ outputs, check_agreement.py recomputes them in PyTorch.
#   twin_agreement.sh TWIN_DUMP REPO_DIR WORK_DIR
# Exit 77 (CTest: skipped) only when no python3 with torch is installed.
set -euo pipefail
dump=$1 repo=$2 work=$3
py=$("$repo/perf/pytorch/find_python.sh") || { echo "twin_agreement: no python3 with torch and yaml; skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
for m in saga saga-noppe yopo; do
  mkdir -p "$work/$m"
  "$dump" "$repo/models/$m.pt" "$work/$m"
  "$py" "$repo/perf/pytorch/check_agreement.py" "$repo/models/$m.pt" "$work/$m" 1e-5
done
