#!/usr/bin/env python3
"""Whether two saga eval runs flew the same flights: every record of A matches B's for the same
planner, speed and episode in outcome, plans, simulated time, every metric but the measured
latency and wall time, and every point of the 5 Hz path, to 10 significant digits (what records
written before 2026-12-16 hold).

usage: scripts/compare_flights.py A/episodes.jsonl B/episodes.jsonl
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
            records[(r["planner"], r["speed"], r["episode"])] = r
    return records


def same(a, b):
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b or math.isclose(a, b, rel_tol=5e-10, abs_tol=1e-12)
    return a == b


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = load(sys.argv[1]), load(sys.argv[2])
    if a.keys() != b.keys():
        sys.exit(f"different flights: {len(a)} in A, {len(b)} in B, {len(a.keys() & b.keys())} in both")
    differ = []
    for key, ra in sorted(a.items()):
        rb = b[key]
        fields = [k for k in ra if k not in MEASURED and not same(ra[k], rb.get(k))]
        if fields:
            differ.append(f"{key}: {', '.join(fields)}")
    print(f"{len(a)} flights compared, {len(differ)} differ")
    for d in differ[:20]:
        print("  " + d)
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
