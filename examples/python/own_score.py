"""A scoring rule of your own, flown through saga's closed loop.

SAGA proposes its 15 candidates at every depth frame; this rule re-ranks them by the network's
score plus a penalty on candidates whose end point lies near a return of the depth image (a
crude clearance from the camera alone, no map), and flies its pick. Five of the benchmark's maps
at 4 m/s, then the success rate as saga eval counts it, beside the network's own choice.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/own_score.py [--models models] [--maps 5]
"""
import argparse
import time

import numpy as np

import saga


def clearance_from_depth(depth, end_body, fx=80.0, cx=80.0, cy=48.0):
    """The distance from a body-frame point to the nearest depth return in a window around where
    it projects: the camera looks along body x, image u to the right (-y), v down (-z)."""
    x, y, z = end_body
    if x <= 0.1:
        return 0.0
    u, v = cx - fx * y / x, cy - fx * z / x
    h, w = depth.shape
    u0, u1 = int(max(0, u - 12)), int(min(w, u + 13))
    v0, v1 = int(max(0, v - 12)), int(min(h, v + 13))
    if u0 >= u1 or v0 >= v1:
        return 5.0  # outside the image: nothing known, nothing seen
    window = depth[v0:v1, u0:u1]
    hits = window[np.isfinite(window)]
    if hits.size == 0:
        return 5.0
    return max(0.0, float(hits.min()) - x)


def my_choice(proposal, depth):
    best, best_score = None, np.inf
    for i, c in enumerate(proposal.candidates):
        if c.source != "lattice":
            continue
        score = c.score + 2.0 * np.exp(-clearance_from_depth(depth, c.position))
        if score < best_score:
            best, best_score = i, score
    return best  # None (the proposal as it is) when nothing of the lattice is there


def fly(env, rule):
    obs, _ = env.reset()
    while True:
        action = rule(obs) if obs is not None else None
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info["record"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", default="models")
    parser.add_argument("--maps", type=int, default=5)
    parser.add_argument("--speed", type=float, default=4.0)
    args = parser.parse_args()
    t0 = time.time()
    mine, theirs = [], []
    for e in range(args.maps):
        world = saga.Map.generate("pillars", seed=1000 + e)
        env = saga.FlightEnv(world, speed=args.speed, planner="saga", models_dir=args.models)
        mine.append(fly(env, lambda o: my_choice(o["proposal"], o["depth"])))
        theirs.append(fly(env, lambda o: None))
        print(f"map {1000 + e}: my rule {mine[-1].outcome}, SAGA's own choice {theirs[-1].outcome}")
    rate = lambda records: 100.0 * sum(r.outcome == "success" for r in records) / len(records)
    print(f"success at {args.speed:g} m/s on {args.maps} maps: my rule {rate(mine):.0f}%, SAGA {rate(theirs):.0f}% "
          f"({time.time() - t0:.1f} s)")


if __name__ == "__main__":
    main()
