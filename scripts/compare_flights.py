#!/usr/bin/env python3
"""Whether two saga eval runs flew the same flights: every record of A matches B's for the same
planner, speed and episode in outcome, plans, simulated time, every metric but the measured
latency and wall time, and every point of the 5 Hz path, to 10 significant digits (what records
of the first format hold). A journal (an interrupted run's episodes.partial.jsonl) reads as
its flights.

usage: scripts/compare_flights.py [--subset] A/episodes.jsonl B/episodes.jsonl
  --subset: A's flights are a part of B's (a few maps flown again against a full run); only
            those are compared, and each must be in B.
"""
import json
import math
import re
import sys

MEASURED = {"latency_ms", "wall_s"}  # clocks, not flights


def load(path):
    records = {}
    with open(path) as f:
        for line in f:
            if not line.strip():
                continue
            line = re.sub(r"(:\s*|\[\s*|,\s*)(-?)(inf|nan)\b", r"\1null", line)
            r = json.loads(line)
            if "identity" in r and "planner" not in r:
                continue  # a journal's header (an interrupted run's episodes.partial.jsonl)
            records[(r["planner"], r["speed"], r["episode"])] = r
    return records


def same(a, b):
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b or math.isclose(a, b, rel_tol=5e-10, abs_tol=1e-12)
    return a == b


def main():
    args = sys.argv[1:]
    subset = "--subset" in args
    args = [x for x in args if x != "--subset"]
    if len(args) != 2:
        sys.exit(__doc__)
    a, b = load(args[0]), load(args[1])
    if subset:
        if not a.keys() <= b.keys():
            sys.exit(f"{len(a.keys() - b.keys())} flights of A are not in B, e.g. {sorted(a.keys() - b.keys())[0]}")
        b = {k: b[k] for k in a}
    if a.keys() != b.keys():
        sys.exit(f"different flights: {len(a)} in A, {len(b)} in B, {len(a.keys() & b.keys())} in both")
    differ = []
    unshared = set()
    for key, ra in sorted(a.items()):
        rb = b[key]
        # A field one side's records do not have (added to the record since) is no difference
        # in the flight; it is counted apart.
        newer = [k for k in ra.keys() ^ rb.keys() if k not in MEASURED]
        if newer:
            unshared.update(newer)
        fields = [k for k in ra.keys() & rb.keys() if k not in MEASURED and not same(ra[k], rb[k])]
        if fields:
            differ.append(f"{key}: {', '.join(fields)}")
    print(f"{len(a)} flights compared, {len(differ)} differ"
          + (f" (fields in only one side's records, not compared: {', '.join(sorted(unshared))})" if unshared else ""))
    for d in differ[:20]:
        print("  " + d)
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
