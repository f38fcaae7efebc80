"""Recomputes one training step of saga with the PyTorch twin and compares it with the C++ one.

  python3 perf/pytorch/check_train_agreement.py MODEL DUMP_DIR [TOLERANCE]

DUMP_DIR is what tests/train/train_step_dump writes (a batch, two maps' ESDFs, the C++ loss, J and
every parameter's gradient, in float64, for two objectives). The twin runs the network in
training mode and saga_cost.py's objective. Prints the largest differences; exits 1 above
TOLERANCE (1e-5: on the loss terms and J absolutely, on the gradients relative to the largest).
"""
import os
import sys

import numpy as np
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import saga_cost  # noqa: E402
import saga_twin  # noqa: E402

import torch  # noqa: E402


def check(model, case, tol):
    load = lambda name: torch.from_numpy(np.load(os.path.join(case, name + ".npy")))  # noqa: E731
    with open(os.path.join(case, "weights.yaml")) as f:
        w = yaml.safe_load(f)
    net = saga_twin.load(model).double().train()
    grids = []
    for k in range(2):
        meta = load(f"esdf_meta_{k}").tolist()
        grids.append((load(f"esdf_values_{k}"), meta[0:3], meta[3], [int(x) for x in meta[4:7]]))
    esdf = saga_cost.Esdf(grids)
    inputs = {k: load(k) for k in ("velocity", "acceleration", "goal", "R_wb", "position", "map_index")}
    u, score = net(load("depth"), load("obs"))
    loss, traj, score_loss, ranking, J = saga_cost.planner_loss(u, score, inputs, esdf, load("anchors"), w)
    loss.backward()
    ref = load("loss")
    d_loss = max(abs(a - b) for a, b in zip([loss.item(), traj.item(), score_loss.item(), ranking.item()], ref.tolist()))
    d_cost = (J.detach() - load("cost")).abs().max().item()
    g_scale, g_diff, n = 0.0, 0.0, 0
    for name, p in net.cpp_names.items():
        path = os.path.join(case, "grad", name + ".npy")
        if not os.path.exists(path):
            print(f"check_train_agreement: no C++ gradient for {name}", file=sys.stderr)
            return float("inf")
        g = torch.from_numpy(np.load(path)).reshape(p.shape)
        g_scale = max(g_scale, g.abs().max().item())
        g_diff = max(g_diff, (p.grad - g).abs().max().item())
        n += 1
    rel = g_diff / max(g_scale, 1e-30)
    print(f"{os.path.basename(model)} {os.path.basename(case)}: loss {loss.item():.6f} (C++ {ref[0].item():.6f}), "
          f"max |d loss terms| = {d_loss:.2e}, max |dJ| = {d_cost:.2e}, "
          f"gradients of {n} parameters: max |dg| / max |g| = {rel:.2e} (max |g| {g_scale:.3g})")
    if g_scale == 0.0:
        print("check_train_agreement: every gradient is zero", file=sys.stderr)
        return float("inf")
    return max(d_loss, d_cost, rel)


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__.strip().splitlines()[2].strip())
    model, dump = sys.argv[1], sys.argv[2]
    tol = float(sys.argv[3]) if len(sys.argv) == 4 else 1e-5
    torch.set_num_threads(1)
    worst = max(check(model, os.path.join(dump, case), tol) for case in ("default", "extras"))
    if not worst <= tol:
        print(f"check_train_agreement: difference {worst:.2e} above the tolerance {tol:.0e}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
