"""Times the PyTorch twin's eager training step: the network in training mode, saga's cost
(saga_cost.py), backward, gradient clipping and AdamW, on the batch BM_TrainStep uses (uniform
depth and observations, a seeded pillar map's ESDF from a train_step_dump folder).

  python3 perf/pytorch/time_train_twin.py --model models/saga.pt --esdf DUMP/default --batch 16 --threads 2

Prints one line:  mode=py-train arch=saga batch=16 threads=2 iters=N median_ms=... samples_per_s=...
With --profile, LibTorch's profiler table of one run instead (where the time goes, by op).
"""
import argparse
import os
import sys
import time

import numpy as np
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import saga_cost  # noqa: E402
import saga_twin  # noqa: E402

import torch  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", required=True)
    p.add_argument("--esdf", required=True, help="a train_step_dump case folder (its maps, anchors and weights)")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--iters", type=int, default=100)
    p.add_argument("--profile", action="store_true")
    p.add_argument("--bf16", action="store_true", help="the forward under torch.autocast's CPU bfloat16 (train.precision: bf16)")
    a = p.parse_args()
    if a.batch < 1 or a.iters < 1 or a.threads < 1:
        sys.exit("time_train_twin: --batch, --iters and --threads must be >= 1")
    torch.set_num_threads(a.threads)
    net = saga_twin.load(a.model).float().train()
    load = lambda name: torch.from_numpy(np.load(os.path.join(a.esdf, name + ".npy")))  # noqa: E731
    with open(os.path.join(a.esdf, "weights.yaml")) as f:
        w = yaml.safe_load(f)
    meta = load("esdf_meta_0").tolist()
    esdf = saga_cost.Esdf([(load("esdf_values_0"), meta[0:3], meta[3], [int(x) for x in meta[4:7]])])
    anchors = load("anchors").float()
    H, W, B = net.cfg["model"]["input_height"], net.cfg["model"]["input_width"], a.batch
    g = torch.Generator().manual_seed(1)
    depth = torch.rand(B, 1, H, W, generator=g)
    obs = torch.rand(B, 9, generator=g) - 0.5
    inputs = {"velocity": torch.rand(B, 3, generator=g), "acceleration": torch.rand(B, 3, generator=g),
              "goal": torch.rand(B, 3, generator=g) * 10 + 1, "R_wb": torch.eye(3).expand(B, 3, 3).contiguous(),
              "position": torch.rand(B, 3, generator=g) * 4, "map_index": torch.zeros(B, dtype=torch.int64)}
    opt = torch.optim.AdamW(net.parameters(), lr=1.5e-4, weight_decay=1e-2)

    def step():
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=a.bf16):
            u, score = net(depth, obs)
        u, score = u.float(), score.float()
        loss = saga_cost.planner_loss(u, score, inputs, esdf, anchors, w)[0]
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 5.0)
        opt.step()

    for _ in range(10):
        step()
    if a.profile:
        with torch.autograd.profiler.profile() as prof:
            for _ in range(10):
                step()
        print(prof.key_averages().table(sort_by="self_cpu_time_total", row_limit=25))
        return
    times = []
    for _ in range(a.iters):
        t0 = time.perf_counter_ns()
        step()
        times.append((time.perf_counter_ns() - t0) / 1e6)
    times.sort()
    med = times[len(times) // 2]
    print(f"mode=py-train{'-bf16' if a.bf16 else ''} arch={net.arch} batch={B} threads={a.threads} iters={a.iters} median_ms={med:.2f} "
          f"samples_per_s={B / med * 1e3:.1f}")


if __name__ == "__main__":
    main()
