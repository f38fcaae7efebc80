#!/usr/bin/env python3
"""No call takes two random draws as its arguments.

C++ leaves the order of a call's arguments unspecified (GCC evaluates the last first, clang the
first), so Vec3(rng.uniform(...), rng.uniform(...), ...) makes other maps, noise and training data
on another compiler. One draw a statement instead. Every call's argument list in the library, the
apps, the ROS nodes and the Python bindings is parsed (parentheses matched, over lines, comments
and strings left out); two or more of its top-level arguments that draw fail the check.

usage: tests/repo/sequenced_draws.py REPO_ROOT
"""
import os
import re
import sys

DRAW = re.compile(r"\b\w*rng\w*\s*(\.|->)\s*(uniform|normal|below|bernoulli|next_u64)\s*\(")
FOLDERS = ("src", "include", "apps", "ros/src", "python/src")


def strip(text):
    """Comments and string literals blanked, lengths kept (so that offsets stay line-true)."""
    out, i, n = [], 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif text[i] in "\"'":
            q, j = text[i], i + 1
            while j < n and text[j] != q:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (j + 1 - i)); i = j + 1
        else:
            out.append(text[i]); i += 1
    return "".join(out)


def offenders(text):
    """(line, call text) for every argument list with two drawing top-level arguments."""
    s = strip(text)
    found, stack = [], []  # stack of (open index, [argument start indices])
    for i, c in enumerate(s):
        if c == "(":
            stack.append((i, [i + 1]))
        elif c == "," and stack:
            stack[-1][1].append(i + 1)
        elif c == ")" and stack:
            start, args = stack.pop()
            bounds = args + [i + 1]
            drawing = sum(1 for a, b in zip(bounds, bounds[1:]) if DRAW.search(s[a:b - 1]))
            if drawing >= 2:
                found.append((s.count("\n", 0, start) + 1, " ".join(s[start:i + 1].split())[:120]))
    # Only the innermost list that has the pair (its callers contain it too).
    found.sort()
    kept = []
    for line, call in found:
        if not any(line == l and call in c for l, c in kept):
            kept.append((line, call))
    return kept


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    if offenders("auto p = Vec3(rng.uniform(0, f(1)),\n rng.uniform(0, 1), 0.0);") == [] or \
            offenders("const double a = rng.uniform(), b = rng.normal(0, 1); v = Vec3(a, b, 0);"):
        sys.exit("sequenced_draws: the checker itself is wrong")
    bad = []
    for folder in FOLDERS:
        for base, _, files in os.walk(os.path.join(root, folder)):
            for f in files:
                if f.endswith((".cpp", ".hpp", ".h")):
                    path = os.path.join(base, f)
                    with open(path, encoding="utf-8", errors="replace") as fh:
                        for line, call in offenders(fh.read()):
                            bad.append(f"{os.path.relpath(path, root)}:{line}: {call}")
    if bad:
        print("\n".join(bad), file=sys.stderr)
        sys.exit("sequenced_draws: these calls draw two random numbers as their arguments (unspecified order); "
                 "draw one a statement")
    print("sequenced_draws: no call draws two random numbers as its arguments")


if __name__ == "__main__":
    main()
