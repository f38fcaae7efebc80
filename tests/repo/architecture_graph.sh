#!/usr/bin/env bash
# docs/architecture.md's graph is the link graph CMake reports: the project configured afresh
# (LibTorch, the apps, and the ROS nodes and Python module where their packages are found, as the
# document's build) with --graphviz, read by scripts/architecture_graph.py, edge for edge.
#   tests/repo/architecture_graph.sh REPO_ROOT WORK_DIR
set -euo pipefail
root=${1:?usage: architecture_graph.sh REPO_ROOT WORK_DIR}
work=${2:?usage: architecture_graph.sh REPO_ROOT WORK_DIR}
rm -rf "$work" && mkdir -p "$work/dot"
cmake -S "$root" -B "$work" -G Ninja -DSAGA_BUILD_TESTS=OFF -DSAGA_BUILD_BENCHMARKS=OFF --graphviz="$work/dot/saga.dot" \
  > "$work/configure.log" 2>&1 || { tail -20 "$work/configure.log" >&2; echo "architecture_graph: cmake failed" >&2; exit 1; }
python3 "$root/scripts/architecture_graph.py" "$work/dot/saga.dot" --check "$root/docs/architecture.md" ||
  { echo "architecture_graph: redraw it with: python3 scripts/architecture_graph.py $work/dot/saga.dot" >&2; exit 1; }
# The check itself: a graph with an edge the document lacks is refused.
python3 - "$root/scripts/architecture_graph.py" "$work/dot/saga.dot" "$root/docs/architecture.md" "$work" << 'PY'
import re, subprocess, sys
script, dot, doc, work = sys.argv[1:5]
text = open(doc).read()
block = re.search(r"```mermaid\n(.*?)```", text, re.S).group(1)
first = re.search(r"^\s*(\w+) --> (\w+)\s*$", block, re.M).group(0)
open(work + "/short.md", "w").write(text.replace(first + "\n", "", 1))
r = subprocess.run([sys.executable, script, dot, "--check", work + "/short.md"], capture_output=True, text=True)
if r.returncode != 1 or "the document does not draw it" not in r.stderr:
    sys.exit("architecture_graph: a document missing an edge was not refused: " + r.stderr)
PY
echo "architecture_graph: docs/architecture.md draws CMake's link graph"
