"""Summarises perf/compare.sh's log: one line per timed run (bench_forward, time_twin.py).

For each model and batch: the median over rounds of each form's median time, the worst p99/median,
and the ratios the performance targets are stated in (docs/performance.md).
"""
import collections
import statistics
import sys


def parse(path):
    runs = []
    with open(path) as f:
        for line in f:
            if not line.startswith("mode="):
                continue
            runs.append(dict(kv.split("=", 1) for kv in line.split()))
    return runs


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: summarize.py LOG")
    runs = parse(sys.argv[1])
    peaks = [float(r["peak_gmacs"]) for r in runs if r["mode"] == "cpp-peak"]
    by = collections.defaultdict(list)
    macs = {}
    for r in runs:
        if r["mode"] == "cpp-peak":
            continue
        by[(r["arch"], int(r["batch"]), r["mode"])].append(r)
        if "macs" in r:
            macs[r["arch"]] = int(r["macs"])
    if not by:
        sys.exit("summarize.py: no timed runs in " + sys.argv[1])
    peak = statistics.median(peaks) if peaks else float("nan")
    rounds = max(len(v) for v in by.values())
    print(f"Rounds: {rounds}, alternating; one thread, pinned to one core. "
          f"This core's FP32 FMA peak (bench_forward --mode peak): {peak:.1f} G MAC/s "
          f"(range {min(peaks):.1f}-{max(peaks):.1f})." if peaks else f"Rounds: {rounds}.")
    print()
    forms = [("cpp-step", "C++ step"), ("cpp-forward", "C++ forward"), ("cpp-trainable", "C++ trainable form"),
             ("py-eager", "Python eager"), ("py-frozen", "Python frozen TorchScript")]
    print("| model | batch | " + " | ".join(name + " (us/sample)" for _, name in forms) +
          " | forward / frozen | step / frozen | step p99 / median | forward G MAC/s (of peak) | faults per call |")
    print("|" + "---|" * (len(forms) + 7))
    archs = sorted({a for a, _, _ in by}, key=lambda a: ["saga", "saga-noppe", "yopo"].index(a)
                   if a in ("saga", "saga-noppe", "yopo") else 9)
    for arch in archs:
        for batch in sorted({b for a, b, _ in by if a == arch}):
            med = {}
            cells = []
            for mode, _ in forms:
                rs = by.get((arch, batch, mode), [])
                if not rs:
                    cells.append("-")
                    continue
                med[mode] = statistics.median(float(r["per_sample_us"]) for r in rs)
                cells.append(f"{med[mode]:.0f}")

            def ratio(a, b):
                return f"{med[a] / med[b]:.2f}x" if a in med and b in med else "-"

            steps = by.get((arch, batch, "cpp-step"), [])
            tail = max((float(r["p99_us"]) / float(r["median_us"]) for r in steps), default=None)
            faults = by.get((arch, batch, "cpp-forward"), [])
            fault = max((float(r["faults_per_call"]) for r in faults), default=None)
            rate = "-"
            if "cpp-forward" in med and arch in macs:
                g = macs[arch] / med["cpp-forward"] / 1e3
                rate = f"{g:.1f} ({100 * g / peak:.0f}%)" if peaks else f"{g:.1f}"
            print(f"| {arch} | {batch} | " + " | ".join(cells) + f" | {ratio('cpp-forward', 'py-frozen')} | "
                  f"{ratio('cpp-step', 'py-frozen')} | " + (f"{tail:.2f}" if tail else "-") + f" | {rate} | " +
                  (f"{fault:.2f}" if fault is not None else "-") + " |")


if __name__ == "__main__":
    main()
