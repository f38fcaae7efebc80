#!/usr/bin/env bash
# The C++ of docs/architecture.md is the part of examples/cpp/plan_one_frame.cpp between its
# "docs:begin" and "docs:end" markers, word for word (the build compiles that file), and the
# program plans a frame with the shipped model: the snippet a reader copies compiles and runs.
#   tests/repo/docs_snippet.sh REPO_ROOT [PLAN_ONE_FRAME_EXECUTABLE]
set -euo pipefail
root=${1:?usage: docs_snippet.sh REPO_ROOT [PLAN_ONE_FRAME]}
python3 - "$root/examples/cpp/plan_one_frame.cpp" "$root/docs/architecture.md" << 'PY'
import re, sys
example = open(sys.argv[1]).read()
if example.count("  // docs:begin\n") != 1 or example.count("  // docs:end\n") != 1:
    sys.exit("docs_snippet: examples/cpp/plan_one_frame.cpp must hold one docs:begin and one docs:end marker")
part = example.split("  // docs:begin\n", 1)[1].split("  // docs:end\n", 1)[0]
part = "".join(l[2:] if l.startswith("  ") else l for l in part.splitlines(True))
blocks = re.findall(r"^```cpp\n(.*?)^```$", open(sys.argv[2]).read(), re.S | re.M)
if not any(part in b for b in blocks):
    sys.exit("docs_snippet: no ```cpp block of docs/architecture.md holds examples/cpp/plan_one_frame.cpp's part "
             "between its markers; the part is:\n" + part)
PY
if [ $# -ge 2 ]; then
  out=$("$2" "$root/models" 2>&1) || { echo "docs_snippet: plan_one_frame failed: $out" >&2; exit 1; }
  grep -q "^saga+check: status 0, candidate [0-9]* of 15, " <<< "$out" || { echo "docs_snippet: unexpected output: $out" >&2; exit 1; }
  echo "$out"
fi
echo "docs_snippet: the documented C++ is the compiled example's"
