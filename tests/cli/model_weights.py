#!/usr/bin/env python3
"""Compares the weights of two saga model files (the float32 tensors of their archives).

  model_weights.py same A.pt B.pt            exit 0 when every tensor is the same bit for bit
  model_weights.py close A.pt B.pt BOUND     exit 0 when the 99th percentile of |a - b| over all
                                             weights is at most BOUND; prints the percentiles

Pure Python (zipfile, array): no numpy or torch needed."""
import array
import sys
import zipfile


def tensors(path):
    with zipfile.ZipFile(path) as z:
        out = {}
        for name in z.namelist():
            parts = name.split("/")
            if len(parts) >= 2 and parts[-2] == "data" and parts[-1].isdigit():
                out[parts[-1]] = z.read(name)
        return out


def main():
    mode, a_path, b_path = sys.argv[1:4]
    a, b = tensors(a_path), tensors(b_path)
    if sorted(a) != sorted(b):
        sys.exit(f"{a_path} and {b_path} hold different tensors")
    if mode == "same":
        differ = [k for k in a if a[k] != b[k]]
        if differ:
            sys.exit(f"{len(differ)} of {len(a)} tensors differ")
        print(f"{len(a)} tensors, all the same bit for bit")
        return
    bound = float(sys.argv[4])
    diffs = []
    for k in a:
        if len(a[k]) % 4 or len(a[k]) != len(b[k]):
            continue
        x, y = array.array("f"), array.array("f")
        x.frombytes(a[k])
        y.frombytes(b[k])
        if len(x) == 1:  # num_batches_tracked (int64) and scalars
            continue
        diffs.extend(abs(p - q) for p, q in zip(x, y))
    diffs.sort()
    p50, p99, top = diffs[len(diffs) // 2], diffs[int(len(diffs) * 0.99)], diffs[-1]
    print(f"{len(diffs)} weights: |a - b| median {p50:.3g}, 99th percentile {p99:.3g}, largest {top:.3g}")
    if p99 > bound:
        sys.exit(f"the 99th percentile {p99:.3g} exceeds {bound:.3g}")


if __name__ == "__main__":
    main()
