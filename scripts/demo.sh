#!/usr/bin/env bash
# The README's first command: install, build, run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
./build/apps/saga/saga demo "$@"
