"""Exports a saga model file as ONNX (saga export --onnx, docs/deployment.md).

The network is saga.torch's (torch.py beside this file) loaded from the C++ model file, so the weights come
from the C++ side; the heads are then rewritten in an export form that computes the same function
with operators every runtime takes, OpenCV 4.6's DNN module included (it has no LayerNormalization,
no Einsum, and broadcasts an elementwise operator along one axis only):

  * every per-token layer runs on [B*N, C] rows as Gemm (a linear layer on a 3-D tensor would be
    MatMul + a broadcast Add);
  * layer norm as Gemm by a constant averaging matrix (the row mean in every column), same-shape
    Sub, Mul, Pow(-0.5), and its affine part folded into the next linear layer (norm1 into the
    attention's qkv) or applied as a diagonal Gemm (norm2);
  * the attention's 1/sqrt(d) folded into the query weights;
  * the goal modulation's second layer tiled over the N tokens, so that [gamma, beta] arrive per
    token with no broadcast;
  * the polar positional encoding W_pe a_i + b_pe (a constant row per token) as the bias of a Gemm
    of the observation with zero weights: [B, N*C] rows with no broadcast over the batch;
  * YOPO's per-anchor rotation of the observation (an einsum) as one Gemm by a constant [9, 9N].

Inputs: depth [B, 1, H, W] float32 in [0, 1] (metres / max_depth_m, clamped, no return = 1);
observation [B, 9] float32 (normalize_observation: velocity / v_max, acceleration / a_max, goal
direction and distance, body frame). Outputs: refinement [B, N, 9] in [-1, 1] (tanh; decode_anchor
turns it into the terminal state), score [B, N] >= 0 (softplus; lower is better). B is dynamic.

Usage: python3 -m saga.onnx_export MODEL.pt OUT.onnx [--opset 13] [--check]   (saga export runs it)
  --check: onnx.checker on the file, and the export form against the twin on seeded inputs.
Writes OUT.onnx atomically, and OUT.onnx's metadata carries the model's configuration (YAML).
"""
import argparse
import math
import os
import sys

import torch

if __package__:  # python3 -m saga.onnx_export, or imported from the package
    from . import torch as saga_twin
else:  # loaded by its path (saga export: the package's C++ extension is not needed for this)
    import importlib.util

    _spec = importlib.util.spec_from_file_location(
        "saga_torch_twin", os.path.join(os.path.dirname(os.path.abspath(__file__)), "torch.py"))
    saga_twin = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(saga_twin)


def linear(w, b=None):
    """A torch Linear with the given weight [out, in] and bias [out]."""
    m = torch.nn.Linear(w.shape[1], w.shape[0], bias=b is not None)
    with torch.no_grad():
        m.weight.copy_(w)
        if b is not None:
            m.bias.copy_(b)
    return m


class RowNorm(torch.nn.Module):
    """Layer norm without its affine part over the columns of [R, C], in OpenCV-friendly ops."""

    def __init__(self, C, eps):
        super().__init__()
        self.mean = linear(torch.full((C, C), 1.0 / C))  # every column: the row's mean
        self.eps = eps

    def forward(self, x):
        c = x - self.mean(x)
        var = self.mean(c * c)
        return c * torch.pow(var + self.eps, -0.5)


class SagaExportHead(torch.nn.Module):
    def __init__(self, head, cfg):
        super().__init__()
        C = head.C
        N = cfg["lattice"]["rows"] * cfg["lattice"]["cols"]
        self.C, self.N = C, N
        self.rows, self.cols = cfg["lattice"]["rows"], cfg["lattice"]["cols"]
        heads = head.attention.heads
        self.heads, self.d = heads, C // heads
        with torch.no_grad():
            self.cin = head.proj.weight.shape[1]
            self.proj = linear(head.proj.weight, head.proj.bias)
            # The PPE, one constant row per token, as a Gemm of the observation with zero weights
            # and the rows as its bias: [B, N*C] with no broadcast over the batch (OpenCV 4.6
            # adds a constant to a tensor only when their batch sizes agree).
            if head.ppe is not None:
                pe = head.ppe(head.anchor_angles)  # [N, C]
                self.ppe = linear(torch.zeros(N * C, 9), pe.reshape(-1))
            else:
                self.ppe = None
            self.norm1 = RowNorm(C, head.norm1.eps)
            # qkv(g1 * n + b1) = (W g1) n + (W b1 + b), the query rows scaled by 1/sqrt(d).
            W, b = head.attention.qkv.weight.clone(), head.attention.qkv.bias.clone()
            b = b + W @ head.norm1.bias
            W = W * head.norm1.weight.unsqueeze(0)
            s = 1.0 / math.sqrt(self.d)
            W[:C] *= s
            b[:C] *= s
            self.qkv = linear(W, b)
            self.out = linear(head.attention.out.weight, head.attention.out.bias)
            self.mod1 = linear(head.modulation[0].weight, head.modulation[0].bias)
            # The second modulation layer once per token: [N * 2C] outputs, token-major.
            self.mod2 = linear(head.modulation[2].weight.repeat(N, 1), head.modulation[2].bias.repeat(N))
            self.norm2 = RowNorm(C, head.norm2.eps)
            self.affine2 = linear(torch.diag(head.norm2.weight), head.norm2.bias)
            self.head = linear(head.head.weight, head.head.bias)

    def forward(self, features, obs):
        C, N, h, d = self.C, self.N, self.heads, self.d
        z = self.proj(features.reshape(-1, self.cin, N).transpose(1, 2).reshape(-1, self.cin))  # [B*N, C]
        if self.ppe is not None:
            z = z + self.ppe(obs).reshape(-1, C)
        qkv = self.qkv(self.norm1(z))
        q = qkv[:, :C].reshape(-1, N, h, d).transpose(1, 2)  # [B, h, N, d]
        k = qkv[:, C:2 * C].reshape(-1, N, h, d).permute(0, 2, 3, 1)  # [B, h, d, N]
        v = qkv[:, 2 * C:].reshape(-1, N, h, d).transpose(1, 2)
        a = torch.softmax(torch.matmul(q, k), -1)
        z = z + self.out(torch.matmul(a, v).transpose(1, 2).reshape(-1, C))
        gb = self.mod2(torch.relu(self.mod1(obs))).reshape(-1, 2 * C)  # [B*N, 2C]
        z = self.affine2(self.norm2(z)) * (torch.tanh(gb[:, :C]) + 1) + gb[:, C:]
        return self.head(z)  # [B*N, 10]


class YopoExportHead(torch.nn.Module):
    def __init__(self, head, cfg):
        super().__init__()
        self.N = head.rows * head.cols
        N = self.N
        with torch.no_grad():
            Fd, cin = head.proj.weight.shape[0], head.proj.weight.shape[1]
            self.cin = cin
            self.proj = linear(head.proj.weight.view(Fd, cin), head.proj.bias)
            # rotated[b, n, k, i] = sum_j R_bp[n, j, i] o3[b, k, j]: obs [B, 9] @ M [9, 9N].
            M = torch.zeros(9, N * 9)
            for n in range(N):
                for k in range(3):
                    for i in range(3):
                        for j in range(3):
                            M[3 * k + j, 9 * n + 3 * k + i] = head.R_bp[n, j, i]
            self.rotate = linear(M.t())
            self.rotate.weight.requires_grad_(False)
            convs = [head.mlp[0], head.mlp[2], head.mlp[4]]
            self.mlp = torch.nn.ModuleList([linear(c.weight.view(c.weight.shape[0], -1), c.bias) for c in convs])

    def forward(self, features, obs):
        f = self.proj(features.reshape(-1, self.cin, self.N).transpose(1, 2).reshape(-1, self.cin))
        r = self.rotate(obs).reshape(-1, 9)  # [B*N, 9]
        x = torch.cat([f, r], 1)
        x = torch.relu(self.mlp[0](x))
        x = torch.relu(self.mlp[1](x))
        return self.mlp[2](x)


class ExportNet(torch.nn.Module):
    """depth [B, 1, H, W], observation [B, 9] -> refinement [B, N, 9], score [B, N]."""

    def __init__(self, twin):
        super().__init__()
        cfg = twin.cfg
        self.backbone = twin.backbone
        self.N = cfg["lattice"]["rows"] * cfg["lattice"]["cols"]
        self.head = YopoExportHead(twin.head, cfg) if twin.arch == "yopo" else SagaExportHead(twin.head, cfg)

    def forward(self, depth, observation):
        raw = self.head(self.backbone(depth), observation)  # [B*N, 10]
        refinement = torch.tanh(raw[:, :9]).reshape(-1, self.N, 9)
        score = torch.nn.functional.softplus(raw[:, 9:]).reshape(-1, self.N)
        return refinement, score


def seeded_inputs(cfg, batch, seed):
    g = torch.Generator().manual_seed(seed)
    H, W = cfg["model"]["input_height"], cfg["model"]["input_width"]
    return torch.rand(batch, 1, H, W, generator=g), torch.rand(batch, 9, generator=g) * 2 - 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("model")
    ap.add_argument("out")
    ap.add_argument("--opset", type=int, default=13)
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    if not 11 <= a.opset <= 17:
        sys.exit(f"saga.onnx_export: --opset {a.opset} is out of range [11, 17]")
    twin = saga_twin.load(a.model)
    net = ExportNet(twin).eval()
    depth, obs = seeded_inputs(twin.cfg, 2, 1)
    with torch.no_grad():
        u0, s0 = twin(depth, obs)
        u1, s1 = net(depth, obs)
    err = max((u0 - u1).abs().max().item(), (s0 - s1).abs().max().item())
    if err > 1e-4:
        sys.exit(f"saga.onnx_export: the export form differs from the network by {err:.3g} (bound 1e-4)")
    tmp = a.out + ".tmp"
    axes = {"depth": {0: "batch"}, "observation": {0: "batch"}, "refinement": {0: "batch"}, "score": {0: "batch"}}
    with torch.no_grad():
        torch.onnx.export(net, (depth, obs), tmp, input_names=["depth", "observation"],
                          output_names=["refinement", "score"], dynamic_axes=axes, opset_version=a.opset,
                          do_constant_folding=True)
    import onnx
    model = onnx.load(tmp)
    inline_constant_identities(model)
    # The model file's own configuration text, as saga reads it (ModelConfig::from_yaml).
    config_text = torch.jit.load(a.model, map_location="cpu")._c.getattr("saga_config")
    meta = {"saga_format": "saga-onnx", "saga_arch": twin.arch,
            "saga_config": config_text, "saga_source": os.path.basename(a.model)}
    for k, v in meta.items():
        p = model.metadata_props.add()
        p.key, p.value = k, v
    model.doc_string = ("saga planner network (" + twin.arch + "): depth [B,1,H,W] in [0,1], observation [B,9] "
                        "-> refinement [B,N,9] in [-1,1], score [B,N] >= 0 (lower is better)")
    onnx.save(model, tmp)
    if a.check:
        onnx.checker.check_model(onnx.load(tmp))
    os.replace(tmp, a.out)
    ops = sorted({n.op_type for n in model.graph.node})
    print(f"saga.onnx_export: {a.model} ({twin.arch}) -> {a.out}, opset {a.opset}, export form within {err:.2g} "
          f"of the network; operators: {', '.join(ops)}")


def inline_constant_identities(model):
    """The exporter shares equal weights (the two layer norms' averaging matrices) through Identity
    nodes on one initializer, which OpenCV 4.6 cannot import: their consumers read the initializer."""
    g = model.graph
    weights = {t.name for t in g.initializer}
    alias = {}
    for n in g.node:  # in graph order: an Identity of an Identity of a weight is the weight too
        if n.op_type == "Identity" and (n.input[0] in weights or n.input[0] in alias):
            alias[n.output[0]] = alias.get(n.input[0], n.input[0])
    import onnx
    keep = []
    for n in g.node:
        if n.op_type == "Identity" and n.output[0] in alias:
            continue
        c = onnx.NodeProto()
        c.CopyFrom(n)
        for i, x in enumerate(c.input):
            if x in alias:
                c.input[i] = alias[x]
        keep.append(c)
    for o in g.output:
        if o.name in alias:
            raise ValueError("saga.onnx_export: an output is an alias of a weight")
    del g.node[:]
    g.node.extend(keep)


if __name__ == "__main__":
    main()
