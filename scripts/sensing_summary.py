#!/usr/bin/python3
"""The success rates of several saga eval folders side by side, a row per planner and sensing setup.

    scripts/sensing_summary.py [--speeds 2,3,4] LABEL=FOLDER [LABEL=FOLDER ...] > summary.md

Each FOLDER holds the results.csv of `saga eval`; its rows are grouped by planner, then by LABEL
in the order given, with a column per speed (success %, and the Min. Safety in m). A planner or
speed a folder lacks is left out of that folder's row. Folders given the same LABEL fill one row
per planner (a run's speeds flown in two folders); one cell found in two of them is an error."""
import csv
import sys


def load(folder):
    rows = {}
    with open(f"{folder}/results.csv") as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["planner"], {})[float(r["speed_mps"])] = r
    return rows


def main(argv):
    keep = None
    if len(argv) > 2 and argv[1] == "--speeds":
        keep = {float(v) for v in argv[2].split(",")}
        argv = argv[:1] + argv[3:]
    if len(argv) < 2 or any("=" not in a for a in argv[1:]):
        sys.exit(__doc__)
    parts = [(label, folder, load(folder)) for label, folder in (a.split("=", 1) for a in argv[1:])]
    if keep is not None:
        parts = [(label, folder, {p: {s: r for s, r in v.items() if s in keep} for p, v in rows.items()})
                 for label, folder, rows in parts]
    planners, speeds = [], set()
    labels, merged, source = [], {}, {}  # (planner, label) -> {speed: row}; (planner, label, speed) -> folder
    for label, folder, rows in parts:
        if label not in labels:
            labels.append(label)
        for p, by_speed in rows.items():
            if p not in planners:
                planners.append(p)
            speeds.update(by_speed)
            cell = merged.setdefault((p, label), {})
            for s, r in by_speed.items():
                if s in cell:
                    sys.exit(f"sensing_summary: {p} at {s:g} m/s under '{label}' is in both "
                             f"{source[(p, label, s)]} and {folder}")
                cell[s] = r
                source[(p, label, s)] = folder
    speeds = sorted(speeds)
    head = " | ".join(f"{s:g} m/s" for s in speeds)
    print(f"| planner | sensing | {head} |")
    print("|---|---|" + "---:|" * len(speeds))
    for p in planners:
        for label in labels:
            if (p, label) not in merged:
                continue
            cells = []
            for s in speeds:
                r = merged[(p, label)].get(s)
                if r is None:
                    cells.append("")
                    continue
                safety = f" ({float(r['min_safety_m']):.2f})" if r["min_safety_m"] not in ("", None) else ""
                cells.append(f"{100 * float(r['success_rate']):.0f}%{safety}")
            print(f"| {p} | {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv)
