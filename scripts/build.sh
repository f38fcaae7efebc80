#!/usr/bin/env bash
# Installs what is missing, then configures and builds saga in Release under build/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${SAGA_CMAKE_ARGS:-}
cmake --build build -j "$jobs"
