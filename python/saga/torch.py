"""saga.torch: saga's planner networks in PyTorch, loading saga's own model files.

    import saga.torch
    net = saga.torch.load("models/saga.pt")          # a torch.nn.Module in eval mode, on the CPU
    u, score = net(depth, obs)

Inputs: depth [B, 1, H, W] float32 in [0, 1] (metres / the model's max_depth_m, clamped; no
return = 1; H x W the model's input, 96 x 160 for the shipped models), obs [B, 9] float32 (the
body frame's velocity / v_max, acceleration / a_max, goal direction and distance, as the C++
normalize_observation makes it). Outputs: u [B, N, 9] in [-1, 1] (tanh; each anchor's terminal
position, velocity and acceleration refinement) and score [B, N] >= 0 (softplus, lower is better),
N = rows x cols anchors (15). The same function as the C++ forward, within 1e-5 on every shipped
model (the twin_agreement test); written from the paper and this project's C++ layers, not from
the original Python code.

Three uses: a network users can call, fine-tune or inspect from PyTorch; the ONNX exporter
(saga.onnx_export, behind `saga export`); and an independent check and timing of the C++ layers
(perf/pytorch/: twin_agreement, perf/compare.sh).

A model file is a LibTorch archive (torch::serialize::OutputArchive) whose attributes hold the
format tag, the architecture as YAML and the weights as a sub-module: torch.jit.load reads it.
Needs Debian's python3-torch and python3-yaml; nothing else (not saga's C++ extension).
"""
import math
import os

import torch
import torch.nn.functional as F
import yaml

MODEL_FORMAT = "saga-model"


class ConvBnRelu(torch.nn.Module):
    def __init__(self, cin, cout, k, stride):
        super().__init__()
        self.conv = torch.nn.Conv2d(cin, cout, k, stride, k // 2, bias=False)
        self.bn = torch.nn.BatchNorm2d(cout)

    def forward(self, x):
        return F.relu(self.bn(self.conv(x)))


class BasicBlock(torch.nn.Module):
    def __init__(self, cin, cout, stride):
        super().__init__()
        self.conv1 = torch.nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = torch.nn.BatchNorm2d(cout)
        self.conv2 = torch.nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = torch.nn.BatchNorm2d(cout)
        self.down = None
        if stride != 1 or cin != cout:
            self.down = torch.nn.Sequential(torch.nn.Conv2d(cin, cout, 1, stride, 0, bias=False),
                                            torch.nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.relu(self.bn1(self.conv1(x)))
        y = self.bn2(self.conv2(y))
        return F.relu(y + (self.down(x) if self.down is not None else x))


class Backbone(torch.nn.Module):
    """Compact (five stride-2 conv-BN-ReLU), ResNet-14 or YOPO's ResNet-18; depth -> C x 3 x 5."""

    def __init__(self, kind):
        super().__init__()
        # Each entry keeps the C++ Sequential's index, so that the weight names map one to one.
        self.items = []
        self.kind = kind
        if kind == "compact":
            c = 1
            for out in (16, 32, 64, 96, 128):
                self.items.append(("conv", ConvBnRelu(c, out, 5 if out == 16 else 3, 2)))
                c = out
            self.out_channels = c
        else:
            self.items.append(("conv", ConvBnRelu(1, 64, 7, 2)))
            if kind == "resnet14":
                self.items.append(("pool", torch.nn.MaxPool2d(3, 2, 1)))
                widths = (64, 128, 256)
            else:
                widths = (64, 128, 256, 512)
            c = 64
            for out in widths:
                for b in range(2):
                    self.items.append(("block", BasicBlock(c, out, 2 if b == 0 else 1)))
                    c = out
            self.out_channels = c
        self.layers = torch.nn.ModuleList([m for _, m in self.items])

    def forward(self, x):
        for m in self.layers:
            x = m(x)
        return x

    def load_cpp(self, w, prefix, rec):
        """Copies the C++ names: a conv-BN-ReLU occupies three Sequential slots (conv, bn, relu)."""
        i = 0
        for kind, m in self.items:
            if kind == "conv":
                copy_param(m.conv.weight, w, f"{prefix}.{i}.weight", rec)
                copy_bn(m.bn, w, f"{prefix}.{i + 1}", rec)
                i += 3
            elif kind == "pool":
                i += 1
            else:
                p = f"{prefix}.{i}"
                copy_param(m.conv1.weight, w, f"{p}.conv1.weight", rec)
                copy_bn(m.bn1, w, f"{p}.bn1", rec)
                copy_param(m.conv2.weight, w, f"{p}.conv2.weight", rec)
                copy_bn(m.bn2, w, f"{p}.bn2", rec)
                if m.down is not None:
                    copy_param(m.down[0].weight, w, f"{p}.down.0.weight", rec)
                    copy_bn(m.down[1], w, f"{p}.down.1", rec)
                i += 1


def copy_param(t, w, name, rec):
    """t = the C++ tensor `name` (reshaped: a C++ Linear may be a twin 1x1 conv); rec[name] = t."""
    t.copy_(w[name].reshape(t.shape))
    rec[name] = t


def copy_bn(bn, w, p, rec):
    copy_param(bn.weight, w, f"{p}.weight", rec)
    copy_param(bn.bias, w, f"{p}.bias", rec)
    bn.running_mean.copy_(w[f"{p}.running_mean"])
    bn.running_var.copy_(w[f"{p}.running_var"])


def copy_linear(lin, w, p, rec):
    copy_param(lin.weight, w, f"{p}.weight", rec)
    if lin.bias is not None:
        copy_param(lin.bias, w, f"{p}.bias", rec)


class SelfAttention(torch.nn.Module):
    def __init__(self, dim, heads):
        super().__init__()
        self.heads = heads
        self.qkv = torch.nn.Linear(dim, 3 * dim)
        self.out = torch.nn.Linear(dim, dim)

    def forward(self, x):
        B, N, C = x.shape
        d = C // self.heads
        qkv = self.qkv(x).view(B, N, 3, self.heads, d).permute(2, 0, 3, 1, 4)
        q, k, v = qkv[0], qkv[1], qkv[2]
        attn = torch.softmax(torch.matmul(q, k.transpose(-2, -1)) / math.sqrt(d), -1)
        return self.out(torch.matmul(attn, v).transpose(1, 2).reshape(B, N, C))


class SagaHead(torch.nn.Module):
    """Paper eqs.: tokens, z~ = z + W_pe a + b_pe (PPE), Z1 = Z~ + MHA(LN(Z~)),
    Z2 = LN(Z1)(1 + tanh gamma) + beta with [gamma, beta] = MLP(o), then psi."""

    def __init__(self, cfg, cin):
        super().__init__()
        C = cfg["model"]["hidden_dim"]
        self.C = C
        self.proj = torch.nn.Linear(cin, C)
        self.ppe = torch.nn.Linear(2, C) if cfg["model"]["arch"] == "saga" else None
        self.norm1 = torch.nn.LayerNorm(C)
        self.attention = SelfAttention(C, cfg["model"]["heads"])
        mh = cfg["model"]["modulation_hidden"]
        self.modulation = torch.nn.Sequential(torch.nn.Linear(9, mh), torch.nn.ReLU(), torch.nn.Linear(mh, 2 * C))
        self.norm2 = torch.nn.LayerNorm(C)
        self.head = torch.nn.Linear(C, 10)
        self.register_buffer("anchor_angles", torch.zeros(cfg["lattice"]["rows"] * cfg["lattice"]["cols"], 2))

    def forward(self, features, obs):
        z = self.proj(features.flatten(2).transpose(1, 2))
        if self.ppe is not None:
            z = z + self.ppe(self.anchor_angles).unsqueeze(0)
        z = z + self.attention(self.norm1(z))
        gb = self.modulation(obs).unsqueeze(1)
        gamma, beta = gb[:, :, :self.C], gb[:, :, self.C:]
        z = self.norm2(z) * (1 + torch.tanh(gamma)) + beta
        return self.head(z)

    def load_cpp(self, w, p, rec):
        names = ["proj", "norm1", "attention.qkv", "attention.out", "modulation.0", "modulation.2", "norm2", "head"]
        mods = [self.proj, self.norm1, self.attention.qkv, self.attention.out, self.modulation[0],
                self.modulation[2], self.norm2, self.head]
        if self.ppe is not None:
            names.append("ppe")
            mods.append(self.ppe)
        for n, m in zip(names, mods):
            copy_linear(m, w, f"{p}.{n}", rec)
        self.anchor_angles.copy_(w[f"{p}.anchor_angles"])


class YopoHead(torch.nn.Module):
    """YOPO: the observation rotated into each anchor's frame, tiled, concatenated to a 1x1
    projection of the features, then a 1x1 conv MLP; every anchor on its own."""

    def __init__(self, cfg, cin):
        super().__init__()
        m = cfg["model"]
        self.rows, self.cols = cfg["lattice"]["rows"], cfg["lattice"]["cols"]
        Fd, H = m["yopo_feature_dim"], m["yopo_hidden"]
        self.proj = torch.nn.Conv2d(cin, Fd, 1)
        self.mlp = torch.nn.Sequential(torch.nn.Conv2d(Fd + 9, H, 1), torch.nn.ReLU(), torch.nn.Conv2d(H, H, 1),
                                       torch.nn.ReLU(), torch.nn.Conv2d(H, 10, 1))
        self.register_buffer("R_bp", torch.zeros(self.rows * self.cols, 3, 3))

    def forward(self, features, obs):
        B = features.shape[0]
        o3 = obs.view(B, 3, 3)
        rotated = torch.einsum("nji,bkj->bnki", self.R_bp, o3).reshape(B, self.rows * self.cols, 9)
        tiled = rotated.transpose(1, 2).reshape(B, 9, self.rows, self.cols)
        x = torch.cat([self.proj(features), tiled], 1)
        return self.mlp(x).flatten(2).transpose(1, 2)

    def load_cpp(self, w, p, rec):
        for n, m in (("proj", self.proj), ("mlp.0", self.mlp[0]), ("mlp.2", self.mlp[2]), ("mlp.4", self.mlp[4])):
            copy_linear(m, w, f"{p}.{n}", rec)
        self.R_bp.copy_(w[f"{p}.R_bp"])


class PlannerNet(torch.nn.Module):
    """depth [B, 1, H, W] in [0, 1], obs [B, 9] -> (u [B, N, 9] = tanh, score [B, N] = softplus)."""

    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        self.arch = cfg["model"]["arch"]
        self.backbone = Backbone(cfg["model"]["backbone"])
        cin = self.backbone.out_channels
        self.head = YopoHead(cfg, cin) if self.arch == "yopo" else SagaHead(cfg, cin)

    def forward(self, depth, obs):
        raw = self.head(self.backbone(depth), obs)
        return torch.tanh(raw[:, :, :9]), F.softplus(raw[:, :, 9])


def load(path):
    """Reads a saga model file (saga train's model.pt, models/*.pt) into a PlannerNet in eval mode
    on the CPU, its weights as the C++ stores them; a file that is not one raises ValueError
    naming it."""
    if not os.path.isfile(path):
        raise ValueError(f"{path}: no such model file")
    try:
        archive = torch.jit.load(path, map_location="cpu")
        fmt = archive._c.getattr("saga_format")
    except RuntimeError as e:
        raise ValueError(f"{path}: not a saga model file ({str(e).splitlines()[0]})") from None
    if fmt != MODEL_FORMAT:
        raise ValueError(f"{path}: not a saga model file")
    cfg = yaml.safe_load(archive._c.getattr("saga_config"))
    weights = {n[len("weights."):]: t.detach() for n, t in archive.named_parameters()}
    weights.update({n[len("weights."):]: t.detach() for n, t in archive.named_buffers()})
    net = PlannerNet(cfg)
    net.cpp_names = {}  # C++ parameter name -> the twin's parameter (for gradients)
    with torch.no_grad():
        net.backbone.load_cpp(weights, "backbone.net", net.cpp_names)
        net.head.load_cpp(weights, "yopo_head" if net.arch == "yopo" else "saga_head", net.cpp_names)
    # Every stored tensor must have been used: a renamed layer would otherwise pass silently.
    used = {k for k in weights if not k.endswith("num_batches_tracked")}
    expected = sum(1 for k, _ in net.named_parameters()) + sum(
        1 for k, _ in net.named_buffers() if not k.endswith("num_batches_tracked"))
    if len(used) != expected:
        raise ValueError(f"{path}: {len(used)} stored tensors, the twin has {expected}")
    return net.eval()


def frozen(net, batch):
    """torch.jit.trace + freeze + optimize_for_inference, as a deployment of the twin would."""
    H, W = net.cfg["model"]["input_height"], net.cfg["model"]["input_width"]
    example = (torch.rand(batch, 1, H, W), torch.rand(batch, 9) * 2 - 1)
    with torch.no_grad():
        traced = torch.jit.trace(net, example)
        return torch.jit.optimize_for_inference(torch.jit.freeze(traced))
