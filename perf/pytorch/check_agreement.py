"""Recomputes a model file's outputs with the PyTorch twin and compares them with the C++ ones.

  python3 perf/pytorch/check_agreement.py MODEL DUMP_DIR [TOLERANCE]

DUMP_DIR is what tests/model/twin_dump writes (depth, obs and the C++ outputs of the trainable
and the inference form as .npy). Prints the largest differences; exits 1 above TOLERANCE (1e-5).
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import saga_twin  # noqa: E402

import torch  # noqa: E402


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__.strip().splitlines()[2].strip())
    model, dump = sys.argv[1], sys.argv[2]
    tol = float(sys.argv[3]) if len(sys.argv) == 4 else 1e-5
    torch.set_num_threads(1)
    net = saga_twin.load(model)
    load = lambda name: torch.from_numpy(np.load(os.path.join(dump, name + ".npy")))  # noqa: E731
    depth, obs = load("depth"), load("obs")
    with torch.no_grad():
        u, score = net(depth, obs)
    worst = 0.0
    for form in ("", "_inference"):
        du = (u - load("u" + form)).abs().max().item()
        ds = (score - load("score" + form)).abs().max().item()
        worst = max(worst, du, ds)
        print(f"{os.path.basename(model)}: twin vs C++ {'inference' if form else 'trainable'} form over "
              f"{depth.shape[0]} inputs: max |du| = {du:.2e}, max |dscore| = {ds:.2e}")
    # A twin that ignored its input would agree with nothing; make sure the outputs are not flat.
    if score.std().item() == 0.0:
        print("check_agreement: the scores do not vary over the inputs", file=sys.stderr)
        sys.exit(1)
    if worst > tol:
        print(f"check_agreement: difference {worst:.2e} above the tolerance {tol:.0e}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
