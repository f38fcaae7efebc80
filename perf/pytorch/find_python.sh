#!/usr/bin/env bash
# Prints a python3 that imports torch and yaml (Debian's python3-torch, python3-yaml), or exits 1.
# A pyenv or virtualenv python3 first on PATH often lacks them; /usr/bin/python3 is Debian's.
for py in "${SAGA_PYTHON:-}" python3 /usr/bin/python3; do
  [ -n "$py" ] || continue
  if "$py" -c 'import torch, yaml' >/dev/null 2>&1; then
    command -v "$py"
    exit 0
  fi
done
exit 1
