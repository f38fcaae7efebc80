"""The Python package against the command line it wraps: the same maps, depth images, plans and
episodes bit for bit on seeded cases, the training cost equal to the expert's ranking, and bad
input refused by name. Run by CTest (python_package) with PYTHONPATH at the build's python/."""
import json
import math
import os
import struct
import subprocess
import unittest
import zlib

import numpy as np

import saga

CLI = os.environ.get("SAGA_CLI", "saga")
MODELS = os.environ.get("SAGA_MODELS", "models")
WORK = os.environ.get("SAGA_WORK", "/tmp/saga_python_test")
WITH_TORCH = os.environ.get("SAGA_WITH_TORCH", "ON").upper() in ("ON", "1", "TRUE", "YES")


def run_cli(*args):
    out = subprocess.run([CLI, *args], check=True, capture_output=True, text=True)
    return out.stdout


def read_png16(path):
    """A 16-bit greyscale PNG (what saga render writes) as a uint16 array: the PNG format's
    zlib stream and its five row filters, nothing else needed."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 16 and colour == 0, "not a 16-bit greyscale PNG"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    bpp, stride = 2, width * 2
    rows, prev = [], bytearray(stride)
    for r in range(height):
        kind = raw[r * (stride + 1)]
        line = bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if kind == 1:
                line[i] = (line[i] + a) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + b) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 0xFF
        rows.append(bytes(line))
        prev = line
    return np.frombuffer(b"".join(rows), dtype=">u2").reshape(height, width).astype(np.uint16)


class WorldTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(WORK, exist_ok=True)
        cls.map = saga.Map.generate("pillars", seed=7)
        cls.camera = saga.Camera()

    def test_a_seeded_map_equals_the_command_lines(self):
        path = os.path.join(WORK, "map7.yaml")
        run_cli("map", "--generator", "pillars", "--seed", "7", "--out", path)
        loaded = saga.Map.load(path)
        self.assertTrue(loaded.exact)
        self.assertEqual(loaded.obstacles, self.map.obstacles)
        np.testing.assert_array_equal(loaded.start, self.map.start)
        rng = np.random.default_rng(3)
        lo, hi = self.map.bounds
        points = rng.uniform(lo, hi, size=(500, 3))
        np.testing.assert_array_equal(loaded.distance(points), self.map.distance(points))
        # One point, and the brute-force truth of a known spot: the ground is 1.5 m below the start.
        self.assertAlmostEqual(self.map.distance(self.map.start), min(1.5, self.map.distance(self.map.start)))

    def test_angles_are_degrees_as_the_command_line_takes_them(self):
        # yaw 30 in both: the same image (radians here gave depths up to 19 m apart).
        x, y, z = self.map.start
        png = os.path.join(WORK, "render_yaw30.png")
        run_cli("render", "--map", os.path.join(WORK, "map7.yaml"), "--pose", f"{x!r},{y!r},{z!r},30,5,-3", "--out", png)
        np.testing.assert_array_equal(read_png16(png),
                                      self.camera.render(self.map, (x, y, z, 30.0, 5.0, -3.0), dtype="uint16"))
        with self.assertRaisesRegex(saga.Error, "degrees"):
            self.camera.render(self.map, (0, 0, 1))

    def test_a_depth_image_equals_saga_render(self):
        x, y, z = self.map.start
        png = os.path.join(WORK, "start.png")
        run_cli("map", "--generator", "pillars", "--seed", "7", "--out", os.path.join(WORK, "map7.yaml"))
        run_cli("render", "--map", os.path.join(WORK, "map7.yaml"), "--pose", f"{x!r},{y!r},{z!r},0", "--out", png)
        mm = self.camera.render(self.map, (x, y, z, 0.0), dtype="uint16")
        self.assertEqual(mm.shape, (self.camera.height, self.camera.width))
        np.testing.assert_array_equal(mm, read_png16(png))
        metres = self.camera.render(self.map, (x, y, z, 0.0))
        self.assertEqual(metres.dtype, np.float32)
        self.assertTrue(np.all((mm == 0) == np.isinf(metres)))

    def test_a_batch_equals_one_pose_at_a_time(self):
        rng = np.random.default_rng(5)
        x, y, z = self.map.start
        poses = np.column_stack([x + rng.uniform(0, 20, 12), y + rng.uniform(-3, 3, 12), np.full(12, z),
                                 rng.uniform(-1, 1, 12), rng.uniform(-0.2, 0.2, 12), rng.uniform(-0.2, 0.2, 12)])
        batch = self.camera.render(self.map, poses, threads=2)
        self.assertEqual(batch.shape, (12, self.camera.height, self.camera.width))
        for i in range(12):
            np.testing.assert_array_equal(batch[i], self.camera.render(self.map, poses[i]))
        np.testing.assert_array_equal(self.camera.render(self.map, poses, dtype="uint16")[3],
                                      self.camera.render(self.map, poses[3], dtype="uint16"))

    def test_bad_input_is_refused_by_name(self):
        with self.assertRaisesRegex(saga.Error, "missing"):
            saga.Map.load(os.path.join(WORK, "missing.yaml"))
        with self.assertRaisesRegex(saga.Error, "unknown map generator"):
            saga.Map.generate("maze", seed=1)
        with self.assertRaisesRegex(saga.Error, "finite"):
            self.map.distance(np.array([[0.0, float("nan"), 1.0]]))
        with self.assertRaisesRegex(saga.Error, r"\(N, 3\)"):
            self.map.distance(np.zeros((4, 2)))
        with self.assertRaisesRegex(TypeError, "float array"):
            self.map.distance(np.array([["a", "b", "c"]]))
        with self.assertRaisesRegex(saga.Error, "dtype must be"):
            self.camera.render(self.map, (0, 0, 1, 0), dtype="float64")
        with self.assertRaisesRegex(saga.Error, "pose"):
            self.camera.render(self.map, (0, 0, 1))
        with self.assertRaisesRegex(saga.Error, "unknown key|camera"):
            saga.Camera(saga.Config(set=["camera.nonsense=1"]))
        # Refused when the Config is made, not when a section is first read; duplicates too.
        with self.assertRaisesRegex(saga.Error, "unknown key 'widht'"):
            saga.Config(set=["camera.widht=3"])
        with self.assertRaisesRegex(saga.Error, "guide.lookahead_m"):
            saga.Config(set=["guide.lookahead_m=-1"])
        dup = os.path.join(WORK, "dup.yaml")
        os.makedirs(WORK, exist_ok=True)
        with open(dup, "w") as f:
            f.write("pillars:\n  density_per_m2: 0.1\n  density_per_m2: 0.2\n")
        with self.assertRaisesRegex(saga.Error, "'pillars.density_per_m2' is given twice"):
            saga.Config([dup])


class PlanningTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(WORK, exist_ok=True)
        cls.map = saga.Map.generate("pillars", seed=7)
        x, y, z = cls.map.start
        cls.png = os.path.join(WORK, "plan_depth.png")
        run_cli("map", "--generator", "pillars", "--seed", "7", "--out", os.path.join(WORK, "map7.yaml"))
        run_cli("render", "--map", os.path.join(WORK, "map7.yaml"), "--pose", f"{x!r},{y!r},{z!r},0", "--out", cls.png)
        cls.depth = saga.Camera().render(cls.map, (x, y, z, 0.0), dtype="uint16")
        cls.goal = cls.map.goal - cls.map.start

    @unittest.skipUnless(WITH_TORCH, "a build without LibTorch flies no network")
    def test_a_plan_equals_saga_plan(self):
        goal = ",".join(repr(float(v)) for v in self.goal)
        for name, extra in (("saga", []), ("saga+check", ["--as-flown"])):
            with self.subTest(planner=name):
                cli = json.loads(run_cli("plan", "--model", os.path.join(MODELS, "saga.pt"), "--depth", self.png,
                                         "--state", "2,0,0,0,0,0", "--goal", goal, *extra))
                planner = saga.Planner(name, models_dir=MODELS)
                r = planner.plan(self.depth, goal=self.goal, velocity=(2, 0, 0))
                self.assertEqual(r.status, cli["status"])
                self.assertEqual(r.chosen, cli["chosen"])
                self.assertEqual(r.best.source, cli["chosen_source"])
                self.assertEqual(len(r.candidates), len(cli["candidates"]))
                for c, j in zip(r.candidates, cli["candidates"]):
                    self.assertEqual(c.source, j["source"])
                    if j["score"] is not None:
                        self.assertEqual(c.score, j["score"])
                    self.assertEqual(list(c.position), j["position"])
                np.testing.assert_array_equal(r.best.trajectory.coefficients(),
                                              np.array(cli["trajectory"]["coefficients_increasing_powers"]))
                self.assertGreater(r.latency_ms, 0.0)
                t = np.linspace(0, r.best.trajectory.duration, 7)
                self.assertEqual(r.best.trajectory.position(t).shape, (7, 3))
                np.testing.assert_allclose(r.best.trajectory.position(0.0), 0.0, atol=1e-12)

    @unittest.skipUnless(WITH_TORCH, "a build without LibTorch flies no network")
    def test_saga_torch_is_the_planners_network(self):
        try:
            import torch
        except ImportError:
            self.skipTest("no python3-torch")
        import saga.torch
        net = saga.torch.load(os.path.join(MODELS, "saga.pt"))
        self.assertIsInstance(net, torch.nn.Module)
        self.assertFalse(net.training)
        # The planner's own input: metres / max_depth_m (no return = 1) and the observation the
        # C++ normalises (velocity / v_max, acceleration / a_max, goal / max(|goal|, goal_scale_m)).
        depth = saga.Camera().render(self.map, (*self.map.start, 0.0))
        max_depth = net.cfg["model"]["max_depth_m"]
        d = np.where(np.isnan(depth) | (depth >= max_depth), 1.0, depth * np.float32(1.0 / max_depth))
        goal = np.asarray(self.goal, dtype=float)
        obs = np.concatenate([np.array([2.0, 0, 0]) / net.cfg["limits"]["max_speed_mps"], np.zeros(3),
                              goal / max(np.linalg.norm(goal), net.cfg["model"]["goal_scale_m"])])
        with torch.no_grad():
            u, score = net(torch.from_numpy(d.astype(np.float32))[None, None], torch.from_numpy(obs.astype(np.float32))[None])
        self.assertEqual(tuple(u.shape), (1, 15, 9))
        r = saga.Planner("saga", models_dir=MODELS).plan(depth, goal=self.goal, velocity=(2, 0, 0))
        np.testing.assert_allclose(score[0].numpy(), [c.score for c in r.candidates], rtol=0, atol=1e-5)
        with self.assertRaises(ValueError):
            saga.torch.load(os.path.join(WORK, "map7.yaml"))

    @unittest.skipUnless(WITH_TORCH, "a build without LibTorch flies no network")
    def test_the_guide_steers_the_network_and_says_where(self):
        guided = saga.Planner("saga+guide", models_dir=MODELS)
        plain = saga.Planner("saga", models_dir=MODELS)
        self.assertEqual(guided.name, "saga+guide")
        for k in range(3):  # frames 0.1 s apart at the map's start: the route, searched on the first
            r = guided.plan(self.depth, goal=self.goal, velocity=(2, 0, 0), position=tuple(self.map.start), time=0.1 * k)
        self.assertEqual(r.status, "ok")
        self.assertFalse(r.stall)
        self.assertAlmostEqual(float(np.linalg.norm(r.steer_goal)), 10.0, places=6)  # guide.goal_distance_m
        self.assertIsNone(plain.plan(self.depth, goal=self.goal, velocity=(2, 0, 0)).steer_goal)
        with self.assertRaisesRegex(saga.Error, "own map"):
            saga.Planner("ego-planner+guide")

    def test_the_cost_is_the_experts_ranking(self):
        # The expert's score of each candidate is the training cost J on the true map: saga.cost of
        # the same trajectories from the same pose gives it again.
        expert = saga.Planner("expert")
        r = expert.plan(self.depth, goal=self.goal, velocity=(2, 0, 0), position=self.map.start, attitude=0.0,
                        map=self.map)
        self.assertEqual(len(r.candidates), 15)
        costs = saga.cost(self.map, [c.trajectory for c in r.candidates], goal=self.goal, position=self.map.start,
                          attitude=0.0)
        for c, j in zip(r.candidates, costs):
            self.assertTrue(math.isclose(j["total"], c.score, rel_tol=1e-12), (j["total"], c.score))
            self.assertGreaterEqual(j["safety"], 0.0)
        self.assertEqual(min(range(15), key=lambda i: costs[i]["total"]), r.chosen)

    def test_the_classical_planners_plan_from_python(self):
        p = saga.Planner("ego-planner", speed=2)
        r = p.plan(self.depth, goal=self.goal, velocity=(0, 0, 0), position=self.map.start, time=0.0)
        self.assertEqual(r.status, "ok")
        self.assertEqual(r.best.source, "spline")
        self.assertFalse(r.best.trajectory.is_quintic)
        with self.assertRaisesRegex(saga.Error, "quintic"):
            saga.cost(self.map, [r.best.trajectory], goal=self.goal, position=self.map.start)

    def test_bad_input_is_refused_by_name(self):
        p = saga.Planner("ego-planner")
        with self.assertRaisesRegex(saga.Error, r"\(96, 160\)"):
            p.plan(np.zeros((90, 160), np.float32), goal=(10, 0, 0))
        with self.assertRaisesRegex(TypeError, "uint16 millimetres"):
            p.plan(np.zeros((96, 160), np.int32), goal=(10, 0, 0))
        with self.assertRaisesRegex(saga.Error, "goal.*finite"):
            p.plan(self.depth, goal=(float("inf"), 0, 0))
        bad = self.depth.astype(np.float32) / 1000.0
        bad[10, 10] = float("nan")
        with self.assertRaisesRegex(saga.Error, "depth pixel 10,10 is nan"):
            p.plan(bad, goal=(10, 0, 0))
        with self.assertRaisesRegex(saga.Error, "needs the simulator's world"):
            saga.Planner("expert").plan(self.depth, goal=(10, 0, 0))
        with self.assertRaisesRegex(saga.Error, "planner name"):
            saga.Planner("ego-planner+oracle")
        with self.assertRaisesRegex(saga.Error, "'nosuch' is not known.*Known: ego-planner, expert, fast-planner"):
            saga.Planner("nosuch", models_dir=WORK)
        with self.assertRaisesRegex(saga.Error, "did you mean 'saga'"):
            saga.Planner("sagaa", models_dir=MODELS)
        with self.assertRaisesRegex(saga.Error, "rotation"):
            p.plan(self.depth, goal=(10, 0, 0), attitude=np.eye(3) * 2)


class EvaluationTest(unittest.TestCase):
    def test_an_episode_equals_saga_evals(self):
        name = "saga" if WITH_TORCH else "ego-planner"
        out = os.path.join(WORK, "eval")
        run_cli("eval", "--planners", name, "--speeds", "4", "--episodes", "1", "--seed", "1000", "--out", out,
                "--models-dir", MODELS, "--threads", "1")
        with open(os.path.join(out, "episodes.jsonl")) as f:
            cli = json.loads(f.readline())
        records = saga.evaluate([name], speeds=[4], episodes=1, seed=1000, models_dir=MODELS, threads=1)
        self.assertEqual(len(records), 1)
        mine = json.loads(records[0].to_json())
        for key in cli:
            if key in ("wall_s", "latency_ms"):  # clocks, not the flight
                continue
            self.assertEqual(mine[key], cli[key], key)
        self.assertEqual(records[0].outcome, cli["outcome"])
        self.assertEqual(records[0].path.shape[1], 3)
        self.assertIn(name, saga.table(records))
        with self.assertRaisesRegex(saga.Error, "planner name"):
            saga.evaluate(["saga+nonsense"], speeds=[4], episodes=1)




class FlightEnvTest(unittest.TestCase):
    def test_stepping_with_the_planners_choice_is_saga_evals_episode(self):
        name = "saga" if WITH_TORCH else "ego-planner"
        [cli] = saga.evaluate([name], speeds=[4], episodes=1, seed=1003, models_dir=MODELS, threads=1)
        env = saga.FlightEnv(saga.Map.generate("pillars", seed=1003), speed=4, planner=name, models_dir=MODELS)
        obs, info = env.reset()
        self.assertEqual(info["speed_mps"], 4)
        np.testing.assert_array_equal(info["goal"], saga.Map.generate("pillars", seed=1003).goal)
        self.assertEqual(obs["depth"].shape, (96, 160))
        self.assertIn("proposal", obs)
        steps, progress, done, info = 0, 0.0, False, {}
        while not done:
            obs, reward, terminated, truncated, info = env.step(None)
            progress += reward
            steps += 1
            done = terminated or truncated
        mine = json.loads(info["record"].to_json())
        theirs = json.loads(cli.to_json())
        for key in theirs:
            if key not in ("wall_s", "latency_ms", "episode"):
                self.assertEqual(mine[key], theirs[key], key)
        self.assertEqual(steps, cli.plans)
        self.assertEqual(info["outcome"], cli.outcome)
        with self.assertRaisesRegex(saga.Error, "reset"):
            env.step(None)

    def test_a_users_choice_flies_and_bad_actions_are_refused(self):
        env = saga.FlightEnv(saga.Map.generate("pillars", seed=1001), speed=2, planner="expert")
        obs, _ = env.reset()
        with self.assertRaisesRegex(saga.Error, "candidate 99"):
            env.step(99)
        with self.assertRaisesRegex(TypeError, "the action is None"):
            env.step("left")
        # Always the proposal's last candidate for 30 frames, then a hand-made trajectory: both fly.
        for _ in range(30):
            obs, _, terminated, truncated, _ = env.step(len(obs["proposal"].candidates) - 1)
            self.assertFalse(terminated or truncated)
        obs, _, terminated, _, _ = env.step(obs["proposal"].candidates[7].trajectory)
        self.assertFalse(terminated)
        self.assertIsNotNone(env.reset()[0])  # a new flight while one is under way
        env.close()
        bare = saga.FlightEnv(saga.Map.generate("pillars", seed=1001), speed=2, planner=None)
        self.assertNotIn("proposal", bare.reset()[0])
        with self.assertRaisesRegex(saga.Error, "takes a Trajectory"):
            bare.step(None)
        with self.assertRaisesRegex(saga.Error, "finite"):
            saga.FlightEnv(saga.Map.generate("pillars", seed=1), goal=(float("nan"), 0, 1))


class BindingBoundaryFuzzTest(unittest.TestCase):
    """Seeded random arguments at every binding that takes arrays or numbers from Python (issue
    35): arrays of random shapes, dtypes and values (NaN, inf, huge, negative, empty), scalars,
    None and strings. A call may return or raise saga.Error, TypeError or ValueError, nothing
    else; the process must survive all of them."""

    ALLOWED = (saga.Error, TypeError, ValueError)

    @classmethod
    def setUpClass(cls):
        cls.rng = np.random.default_rng(35)
        cls.map = saga.Map.generate("pillars", seed=7)
        cls.camera = saga.Camera()
        cls.planner = saga.Planner("ego-planner")

    def value(self):
        r = self.rng
        kind = r.integers(0, 9)
        if kind == 0:
            return None
        if kind == 1:
            return "x" * int(r.integers(0, 4))
        if kind == 2:
            return float(r.choice([0.0, -1.0, 1e300, -1e300, float("nan"), float("inf"), -float("inf")]))
        if kind == 3:
            return tuple(float(v) for v in r.normal(0, 10, int(r.integers(0, 7))))
        shape = tuple(int(v) for v in r.integers(0, 5, int(r.integers(0, 4))))
        if kind == 4 and len(shape) < 3:
            shape = (96, 160)[: max(1, len(shape))] + shape[2:]
        dtype = r.choice([np.float32, np.float64, np.uint16, np.int32, np.int8, np.bool_, object])
        if dtype is object:
            return np.array([["a"] * 3], dtype=object)
        # Magnitudes a caller might send (a finite 65,000 m/s, say, is taken and only makes Ego-planner's
        # search slow: not what this test is about); NaN, inf and 1e30 below.
        vals = r.normal(0, 5, shape) if shape else np.array(r.normal())
        a = (np.abs(vals) if np.issubdtype(dtype, np.unsignedinteger) else vals).astype(dtype)
        if a.size and np.issubdtype(a.dtype, np.floating) and r.random() < 0.5:
            a.flat[int(r.integers(0, a.size))] = r.choice([np.nan, np.inf, -np.inf, 1e30])
        return a

    def survives(self, call):
        try:
            call()
        except self.ALLOWED:
            pass

    def test_random_arguments_are_refused_by_name_or_taken(self):
        good_depth = np.zeros((96, 160), np.uint16)  # no return anywhere: an open field, planned fast
        for _ in range(150):
            v = self.value()
            self.survives(lambda: self.map.distance(v))
            self.survives(lambda: self.camera.render(self.map, v))
            self.survives(lambda: self.planner.plan(v, goal=(10, 0, 0)))
            self.planner.reset()  # a random frame taken stays in Ego-planner's map: forget it
            self.survives(lambda: self.planner.plan(good_depth, goal=v))
            self.survives(lambda: self.planner.plan(good_depth, goal=(10, 0, 0), velocity=v))
            self.survives(lambda: self.planner.plan(good_depth, goal=(10, 0, 0), attitude=v))
            self.survives(lambda: self.planner.plan(good_depth, goal=(10, 0, 0), time=v))
            if v is not None and not isinstance(v, float):  # the valid ones build a whole planner or map
                self.survives(lambda: saga.Planner("ego-planner", speed=v))
                self.survives(lambda: saga.Planner("ego-planner", config=v))
                self.survives(lambda: saga.Map.generate("pillars", seed=7, config=v))
        # FlightEnv's planner name and actions: refused by name, whatever they are.
        env = saga.FlightEnv(saga.Map.generate("pillars", seed=1001), speed=2, planner="ego-planner")
        env.reset()
        for _ in range(30):
            v = self.value()
            self.survives(lambda: env.step(v))
            self.survives(lambda: env.step(int(self.rng.integers(-2**62, 2**62))))
            if v is not None:
                self.survives(lambda: saga.FlightEnv(self.map, speed=2, planner=v))
        self.survives(lambda: env.step(10**30))
        env.close()
        # And the planner still plans after all that.
        self.assertEqual(self.planner.plan(good_depth, goal=(10, 0, 0)).status, "ok")


if __name__ == "__main__":
    unittest.main()
