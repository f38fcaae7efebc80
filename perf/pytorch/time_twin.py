"""Times the PyTorch twin's forward pass on a saga model file: eager or frozen TorchScript.

  python3 perf/pytorch/time_twin.py --model models/saga.pt --mode frozen --batch 1 --iters 300

Prints one line, the same as bench_forward's (perf/bench_forward.cpp):
  mode=py-frozen arch=saga batch=1 threads=1 iters=300 median_us=... p99_us=... per_sample_us=...
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import saga_twin  # noqa: E402

import torch  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", required=True)
    p.add_argument("--mode", choices=["eager", "frozen"], required=True)
    p.add_argument("--batch", type=int, default=1)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--iters", type=int, default=300)
    p.add_argument("--part", choices=["all", "backbone"], default="all",
                   help="time the whole network or the backbone alone")
    a = p.parse_args()
    if a.batch < 1 or a.iters < 1 or a.threads < 1:
        sys.exit("time_twin: --batch, --iters and --threads must be >= 1")
    torch.set_num_threads(a.threads)
    try:
        net = saga_twin.load(a.model)
    except (RuntimeError, ValueError, OSError) as e:
        sys.exit(f"time_twin: cannot load {a.model}: {e}")
    H, W = net.cfg["model"]["input_height"], net.cfg["model"]["input_width"]
    g = torch.Generator().manual_seed(1)
    depth = torch.rand(a.batch, 1, H, W, generator=g)
    obs = torch.rand(a.batch, 9, generator=g) * 2 - 1
    if a.part == "backbone":
        module = net.backbone
        args = (depth,)
    else:
        module = net
        args = (depth, obs)
    if a.mode == "frozen":
        with torch.no_grad():
            module = torch.jit.optimize_for_inference(torch.jit.freeze(torch.jit.trace(module, args)))
    times = []
    with torch.no_grad():
        for _ in range(20):  # warm-up: the profiling executor specialises on the first calls
            module(*args)
        for _ in range(a.iters):
            t0 = time.perf_counter_ns()
            module(*args)
            times.append((time.perf_counter_ns() - t0) / 1e3)
    times.sort()
    med = times[len(times) // 2]
    p99 = times[min(len(times) - 1, int(0.99 * len(times)))]
    print(f"mode=py-{a.mode} arch={net.arch} batch={a.batch} threads={a.threads} iters={a.iters} "
          f"median_us={med:.1f} p99_us={p99:.1f} per_sample_us={med / a.batch:.1f}")


if __name__ == "__main__":
    main()
