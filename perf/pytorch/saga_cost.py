"""The training objective of saga (src/train/cost.cpp) written again in PyTorch, from the paper's
Training Objective and YOPO's terms, for the twin of the training step:

  J = w_s smoothness + w_c safety + w_g (goal + w_l lateral) + w_a acceleration [+ w_b barrier]
  L = w_traj mean J + w_score SmoothL1(score, J detached) [+ w_rank listwise cross-entropy]

Everything is in the body frame of the sample (the trajectory starts at the origin); the ESDF is
sampled trilinearly with the point clamped onto the grid, as saga's EsdfBank. `w` is a dict with
the keys of tests/train/train_step_dump.cpp's weights.yaml.
"""
import torch
import torch.nn.functional as F


class Esdf:
    """Several grids: values (flat, z-major as saga's EsdfGrid), origin, resolution, dims."""

    def __init__(self, grids):
        self.values = torch.cat([g[0] for g in grids])
        offsets, o = [], 0
        for g in grids:
            offsets.append(o)
            o += g[0].numel()
        self.offsets = torch.tensor(offsets, dtype=torch.int64)
        # saga's EsdfBank keeps origins and resolutions in float32, as the values
        self.origin = torch.stack([torch.as_tensor(g[1], dtype=torch.float32) for g in grids])
        self.res = torch.tensor([g[2] for g in grids], dtype=torch.float32)
        self.dims = torch.tensor([g[3] for g in grids], dtype=torch.int64)

    def sample(self, points, map_index):
        """points [B, M, 3] (world), map_index [B] -> distances [B, M], differentiable in the points."""
        dt = points.dtype
        org = self.origin[map_index].to(dt).unsqueeze(1)
        res = self.res[map_index].to(dt).view(-1, 1, 1)
        dims = self.dims[map_index].unsqueeze(1)
        off = self.offsets[map_index].unsqueeze(1)
        g = (points - org) / res
        g = torch.maximum(torch.minimum(g, (dims - 1).to(dt)), torch.zeros_like(g))
        i0 = torch.minimum(g.detach().floor().long(), dims - 2)
        f = g - i0.to(dt)
        nx, ny = dims[..., 0], dims[..., 1]
        out = torch.zeros_like(f[..., 0])
        values = self.values.to(dt)
        for c in range(8):
            dx, dy, dz = c & 1, (c >> 1) & 1, (c >> 2) & 1
            idx = off + ((i0[..., 2] + dz) * ny + (i0[..., 1] + dy)) * nx + (i0[..., 0] + dx)
            wx = f[..., 0] if dx else 1 - f[..., 0]
            wy = f[..., 1] if dy else 1 - f[..., 1]
            wz = f[..., 2] if dz else 1 - f[..., 2]
            out = out + values[idx] * wx * wy * wz
        return out


def decode(u, anchors, w):
    """u [B, N, 9] -> terminal position, velocity, acceleration [B, N, 3] in the body frame.
    anchors [N, 11]: yaw, pitch, R_bp (row-major) of each anchor's primitive frame."""
    yaw = anchors[:, 0] + u[..., 0] * torch.deg2rad(torch.tensor(w["refine_yaw_deg"], dtype=u.dtype))
    pitch = anchors[:, 1] + u[..., 1] * torch.deg2rad(torch.tensor(w["refine_pitch_deg"], dtype=u.dtype))
    r = (u[..., 2] + 1.0) * w["radius_m"]
    p = torch.stack([r * torch.cos(pitch) * torch.cos(yaw), r * torch.cos(pitch) * torch.sin(yaw),
                     r * torch.sin(pitch)], -1)
    R = anchors[:, 2:].reshape(-1, 3, 3).to(u.dtype)
    v = torch.einsum("nij,bnj->bni", R, u[..., 3:6] * w["max_speed_mps"])
    a = torch.einsum("nij,bnj->bni", R, u[..., 6:9] * w["max_accel_mps2"])
    return p, v, a


def quintic(v0, a0, p1, v1, a1, T):
    """Coefficients [B, N, 3, 6] (increasing powers) from (0, v0, a0) to (p1, v1, a1) over T."""
    v0 = v0.unsqueeze(1).expand_as(v1)
    a0 = a0.unsqueeze(1).expand_as(a1)
    c3 = (20 * p1 - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T ** 2) / (2 * T ** 3)
    c4 = (-30 * p1 + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T ** 2) / (2 * T ** 4)
    c5 = (12 * p1 - 6 * (v1 + v0) * T + (a1 - a0) * T ** 2) / (2 * T ** 5)
    return torch.stack([torch.zeros_like(p1), v0, 0.5 * a0, c3, c4, c5], -1)


def squared_derivative_integral(c, T, order):
    """Exact integral over [0, T] of |d^order q / dt^order|^2 summed over the axes: [B, N]."""
    L = 6 - order
    fac = []
    for j in range(L):
        f = 1.0
        for k in range(order):
            f *= j + order - k
        fac.append(f)
    Q = torch.tensor([[T ** (i + j + 1) / (i + j + 1) for j in range(L)] for i in range(L)], dtype=c.dtype)
    d = c[..., order:] * torch.tensor(fac, dtype=c.dtype)
    return torch.einsum("bnal,lm,bnam->bn", d, Q, d)


def trajectory_cost(u, inputs, esdf, anchors, w):
    """J [B, N] of every candidate and its terms."""
    T = w["horizon_s"]
    p1, v1, a1 = decode(u, anchors, w)
    c = quintic(inputs["velocity"], inputs["acceleration"], p1, v1, a1, T)
    smooth = squared_derivative_integral(c, T, 3)
    acc = squared_derivative_integral(c, T, 2)
    n = int(w["safety_samples"])
    t = torch.tensor([T * (k + 1) / n for k in range(n)], dtype=u.dtype)
    basis = t.unsqueeze(1) ** torch.arange(6, dtype=u.dtype)
    pos_b = torch.einsum("bnam,km->bnka", c, basis)
    pos_w = torch.einsum("bij,bnkj->bnki", inputs["R_wb"], pos_b) + inputs["position"].view(-1, 1, 1, 3)
    B, N = pos_w.shape[:2]
    d = esdf.sample(pos_w.reshape(B, N * n, 3), inputs["map_index"]).view(B, N, n)
    if w["ceiling_m"] > 0:
        d = torch.minimum(d, w["ceiling_m"] - pos_w[..., 2])
    safety = torch.exp(-(d - w["safety_d0_m"]) / w["safety_sigma_m"]).mean(2)
    g = inputs["goal"]
    gn = g.norm(dim=1, keepdim=True)
    g_hat = (g / gn).unsqueeze(1)
    proj = (p1 * g_hat).sum(2)
    goal = F.smooth_l1_loss(proj, gn.expand_as(proj), reduction="none")
    lateral = (p1 - proj.unsqueeze(2) * g_hat).square().sum(2).clamp_min(1e-12).sqrt()
    J = (w["smoothness"] * smooth + w["safety"] * safety + w["goal"] * (goal + w["goal_lateral"] * lateral)
         + w["acceleration"] * acc)
    if w["barrier"] > 0:
        J = J + w["barrier"] * (F.relu(w["barrier_m"] - d.min(2).values) / w["barrier_m"]).square()
    return J


def planner_loss(u, score, inputs, esdf, anchors, w):
    """(loss, traj, score loss, ranking loss, J) as saga's planner_loss."""
    J = trajectory_cost(u, inputs, esdf, anchors, w)
    traj = J.mean()
    score_loss = F.smooth_l1_loss(score, J.detach())
    loss = w["traj"] * traj + w["score"] * score_loss
    ranking = torch.zeros((), dtype=u.dtype)
    if w["score_ranking"] > 0:
        tau = w["ranking_temperature"]
        target = torch.softmax(-J.detach() / tau, 1)
        ranking = -(target * torch.log_softmax(-score / tau, 1)).sum(1).mean()
        loss = loss + w["score_ranking"] * ranking
    return loss, traj, score_loss, ranking, J
