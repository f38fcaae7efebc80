"""The overhead of stepping saga's closed loop from Python: one episode flown by saga.evaluate
(the C++ loop alone) and the same episode stepped through saga.FlightEnv with the planner's own
choice (the same flight, bit for bit), alternated ROUNDS times; prints the medians and the
overhead a step.

    PYTHONPATH=build/python /usr/bin/python3 perf/python_env_step.py [PLANNER] [ROUNDS] [MODELS_DIR]
"""
import statistics
import sys
import time

import saga


def main():
    planner = sys.argv[1] if len(sys.argv) > 1 else "saga"
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    models = sys.argv[3] if len(sys.argv) > 3 else "models"
    world = saga.Map.generate("pillars", seed=1000)
    loop, stepped, steps = [], [], 0
    for _ in range(rounds):
        t0 = time.perf_counter()
        [record] = saga.evaluate([planner], speeds=[4], episodes=1, seed=1000, models_dir=models, threads=1)
        loop.append(time.perf_counter() - t0)
        env = saga.FlightEnv(world, speed=4, planner=planner, models_dir=models)
        t0 = time.perf_counter()
        env.reset()
        steps, done = 0, False
        while not done:
            _, _, terminated, truncated, _ = env.step(None)
            steps += 1
            done = terminated or truncated
        stepped.append(time.perf_counter() - t0)
        env.close()
    a, b = statistics.median(loop), statistics.median(stepped)
    print(f"{planner} at 4 m/s, map 1000, {steps} steps ({record.plans} plans), {rounds} alternating rounds: "
          f"C++ loop {a * 1000:.0f} ms, FlightEnv {b * 1000:.0f} ms (medians); overhead {(b - a) / steps * 1e6:.0f} us a step "
          f"({100 * (b - a) / a:.1f}%)")


if __name__ == "__main__":
    main()
