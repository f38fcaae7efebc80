"""Python's render of many poses against the C++ benchmark's, side by side on the same poses.

Writes 1,000 random poses in the default pillar map (seed 7, as bench_world) to a file, then
alternates ROUNDS times: bench_world's BM_RenderDepthPosesFromFile over the file (one thread)
and saga.Camera().render(map, poses, threads=1) from Python (one call, the stack returned as a
numpy array; warm, as the benchmark's iterations are), and prints the medians and their ratio.

    PYTHONPATH=build/python /usr/bin/python3 perf/python_render.py build/perf/bench_world [ROUNDS]
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import saga


def main():
    bench = sys.argv[1] if len(sys.argv) > 1 else "build/perf/bench_world"
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    world = saga.Map.generate("pillars", seed=7)
    rng = np.random.default_rng(1)
    poses = []
    while len(poses) < 1000:
        p = (rng.uniform(-38, 38), rng.uniform(-18, 18), rng.uniform(0.5, 4))
        if world.distance(np.array(p)) < 0.5:
            continue
        poses.append((*p, rng.uniform(-np.pi, np.pi), rng.normal(0, np.radians(10)), rng.normal(0, np.radians(10))))
    poses = np.array(poses)
    camera = saga.Camera()
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        for p in poses:
            f.write(",".join(repr(float(v)) for v in p) + "\n")
        path = f.name
    cpp, py = [], []
    try:
        for _ in range(rounds):
            out = subprocess.run([bench, "--benchmark_filter=BM_RenderDepthPosesFromFile", "--benchmark_format=json",
                                  "--benchmark_min_time=1"], check=True, capture_output=True, text=True,
                                 env={**os.environ, "SAGA_BENCH_POSES": path})
            row = json.loads(out.stdout)["benchmarks"][0]
            cpp.append(row["real_time"] / 1000.0 if row["time_unit"] == "ms" else row["real_time"])
            # Warm, as the benchmark's iterations are: the mean of three calls after a first one.
            stack = camera.render(world, poses, threads=1)
            t0 = time.perf_counter()
            for _ in range(3):
                stack = camera.render(world, poses, threads=1)
            py.append((time.perf_counter() - t0) / 3)
            assert stack.shape == (1000, camera.height, camera.width)
    finally:
        os.unlink(path)
    c, p = statistics.median(cpp), statistics.median(py)
    print(f"1,000 poses, one thread, {rounds} alternating rounds: C++ benchmark {c * 1000:.1f} ms, "
          f"Python Camera.render {p * 1000:.1f} ms (medians); Python / C++ = {p / c:.3f}")


if __name__ == "__main__":
    main()
