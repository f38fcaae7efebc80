"""saga: the SAGA planner (arXiv:2605.02301), its baselines, depth camera, maps, simulator and
benchmark, from Python. A layer over the same C++ the `saga` command line runs, not a second
implementation: a plan, a depth image or an episode here equals the command line's.

    import saga
    m = saga.Map.generate("pillars", seed=7)
    depth = saga.Camera().render(m, (*m.start, 0.0))
    result = saga.Planner("saga+check", speed=4).plan(depth, goal=m.goal - m.start, velocity=(2, 0, 0))

The networks themselves in PyTorch (needs python3-torch; imported only when asked for):

    import saga.torch
    net = saga.torch.load("models/saga.pt")   # a torch.nn.Module, the C++ forward within 1e-5

and the ONNX exporter behind `saga export`: python3 -m saga.onnx_export MODEL.pt OUT.onnx --check
"""
from ._saga import (  # noqa: F401
    Candidate,
    Camera,
    Config,
    Error,
    FlightEnv,
    Map,
    Planner,
    PlanResult,
    Record,
    Trajectory,
    __version__,
    cost,
    evaluate,
    table,
)
