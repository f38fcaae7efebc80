#!/usr/bin/env bash
# Nothing in the repository points outside it: someone who clones the project has only the
# repository, so every comment, document, config and result cites docs/reference.md,
# docs/benchmark.md or a source by its name (arXiv number, repository, paper), never a file
# of the development notes it was first written from. Also: the licence named by the README
# is there.
#   tests/repo/self_contained.sh REPO_ROOT
set -euo pipefail
root=${1:?usage: self_contained.sh REPO_ROOT}
cd "$root"
self=tests/repo/self_contained.sh
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard)
else
  mapfile -t files < <(find . -type f -not -path './build*' -not -path './.git/*' -not -path './runs/*' \
    -not -path './data/*' | sed 's|^\./||')
fi
# The development notes' names, split so that this script does not match itself.
pattern='DESIGN[.]md|REFERENCE[.]md|[.][.]/shared/|saga-paper[.]tex'
bad=0
for f in "${files[@]}"; do
  [ "$f" = "$self" ] && continue
  [ -f "$f" ] || continue
  case "$f" in *.pt|*.png|*.tar.xz|*.gz) continue ;; esac
  if grep -nE "$pattern" "$f" > /tmp/self_contained.$$ 2> /dev/null; then
    sed "s|^|$f:|" /tmp/self_contained.$$ >&2
    bad=1
  fi
done
rm -f /tmp/self_contained.$$
[ "$bad" = 0 ] || { echo "self_contained: the lines above point outside the repository (cite docs/reference.md or docs/benchmark.md)" >&2; exit 1; }
[ -f LICENSE ] && grep -q "BSD 3-Clause" LICENSE || { echo "self_contained: LICENSE with the BSD 3-Clause text is missing" >&2; exit 1; }
grep -q "BSD 3-Clause" README.md || { echo "self_contained: the README does not name the licence" >&2; exit 1; }
echo "self_contained: ${#files[@]} files checked"
