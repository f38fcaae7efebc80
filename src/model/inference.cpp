#include "saga/core/target_clones.hpp"
#include "saga/model/inference.hpp"

#include <ATen/Config.h>
#include <ATen/Context.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels.hpp"
#include "saga/core/error.hpp"

namespace saga::model {

namespace {

// A folded convolution, its weights in the layout the chosen path wants.
struct ConvStep {
  torch::Tensor weight, bias;
  std::vector<int64_t> stride, padding;
  bool relu = false;
};

// [out][in] float weights of a Linear (or a 1x1 Conv2d) by parameter name.
kernels::PackedLinear packed(const torch::OrderedDict<std::string, torch::Tensor>& params, const std::string& name) {
  const torch::Tensor* w = params.find(name + ".weight");
  const torch::Tensor* b = params.find(name + ".bias");
  if (!w) throw error("inference form: the network has no parameter '", name, ".weight'");
  const auto wf = w->detach().to(torch::kFloat32).contiguous();
  const auto out = wf.size(0), in = wf.numel() / out;
  torch::Tensor bf;
  if (b) bf = b->detach().to(torch::kFloat32).contiguous();
  return kernels::PackedLinear(wf.data_ptr<float>(), b ? bf.data_ptr<float>() : nullptr, static_cast<int>(out),
                               static_cast<int>(in));
}

std::vector<float> values(const torch::OrderedDict<std::string, torch::Tensor>& dict, const std::string& name) {
  const torch::Tensor* t = dict.find(name);
  if (!t) throw error("inference form: the network has no tensor '", name, "'");
  const auto c = t->detach().to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

struct Norm {
  std::vector<float> weight, bias;
  double eps = 1e-5;
};

// Loops written lane-wise (no reductions across a vector), compiled for AVX-512, AVX2 and the
// baseline (SAGA_CLONES, saga/core/target_clones.hpp).

constexpr int kLanes = 16;

// torch::nn::LayerNorm over the last dimension: biased variance, eps inside the root.
SAGA_CLONES void layer_norm(const float* x, int rows, int C, const float* weight, const float* bias, double eps,
                            float* y) {
  for (int r = 0; r < rows; ++r) {
    const float* xr = x + static_cast<long>(r) * C;
    float* yr = y + static_cast<long>(r) * C;
    float acc[kLanes] = {};
    int c = 0;
    for (; c + kLanes <= C; c += kLanes)
      for (int l = 0; l < kLanes; ++l) acc[l] += xr[c + l];
    double sum = 0.0;
    for (; c < C; ++c) sum += xr[c];
    for (int l = 0; l < kLanes; ++l) sum += acc[l];
    const float mean = static_cast<float>(sum / C);
    float sq[kLanes] = {};
    for (c = 0; c + kLanes <= C; c += kLanes)
      for (int l = 0; l < kLanes; ++l) sq[l] += (xr[c + l] - mean) * (xr[c + l] - mean);
    double var = 0.0;
    for (; c < C; ++c) var += (xr[c] - mean) * (xr[c] - mean);
    for (int l = 0; l < kLanes; ++l) var += sq[l];
    const float rstd = static_cast<float>(1.0 / std::sqrt(var / C + eps));
    for (c = 0; c < C; ++c) yr[c] = (xr[c] - mean) * rstd * weight[c] + bias[c];
  }
}

// One head of self-attention over N tokens: rows of q, k, v at stride ld, d values each; y at
// stride ldy. kt: scratch of d x np for K transposed (np: N rounded up to 16), s: np scores, so
// that both products run along a row.
SAGA_CLONES void attention_head(const float* q, const float* k, const float* v, int ld, int N, int np, int d,
                                float scale, float* kt, float* s, float* y, int ldy) {
  for (int e = 0; e < d; ++e)
    for (int j = 0; j < np; ++j) kt[e * np + j] = j < N ? k[static_cast<long>(j) * ld + e] : 0.0f;
  for (int i = 0; i < N; ++i) {
    const float* qi = q + static_cast<long>(i) * ld;
    for (int j = 0; j < np; ++j) s[j] = 0.0f;
    for (int e = 0; e < d; ++e)
      for (int j = 0; j < np; ++j) s[j] += qi[e] * kt[e * np + j];
    float mx = -INFINITY;
    for (int j = 0; j < N; ++j) mx = std::max(mx, s[j] * scale);
    float sum = 0.0f;
    for (int j = 0; j < N; ++j) sum += (s[j] = std::exp(s[j] * scale - mx));
    const float inv = 1.0f / sum;
    float* yi = y + static_cast<long>(i) * ldy;
    for (int e = 0; e < d; ++e) yi[e] = 0.0f;
    for (int j = 0; j < N; ++j) {
      const float a = s[j] * inv;
      const float* vj = v + static_cast<long>(j) * ld;
      for (int e = 0; e < d; ++e) yi[e] += a * vj[e];
    }
  }
}

// torch::softplus with beta 1 and threshold 20.
float softplus(float x) { return x > 20.0f ? x : std::log1p(std::exp(x)); }

// Grows a buffer to n floats; never shrinks, so a steady batch size allocates once.
float* ensure(std::vector<float>& v, size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}

}  // namespace

struct InferenceNet::Impl {
  ModelConfig config;
  bool onednn = false;
  kernels::Isa isa = kernels::Isa::kScalar;
  int anchors = 0, feature_channels = 0;

  // Backbone: each step's convs (a weight left undefined where the step has none) and, for a
  // max-pool, its parameters.
  struct Step {
    BackboneStep::Kind kind;
    ConvStep conv, conv2, down;
    int pool_kernel = 3, pool_stride = 2, pool_padding = 1;
  };
  std::vector<Step> steps;

  // SAGA head
  kernels::PackedLinear proj, qkv, attn_out, mod0, mod2, head;
  std::vector<float> ppe;  // [anchors][C]: W_pe a_i + b_pe, or empty
  Norm norm1, norm2;
  // YOPO head
  kernels::PackedLinear yproj, mlp0, mlp2, mlp4;
  std::vector<float> R_bp;  // [anchors][3][3]

  // Buffers kept between calls.
  std::vector<float> tokens, z, t, qkv_buf, y, tmp, gb, hidden, raw, u, score, scores;

  ConvStep prepare(const FoldedConv& f) const {
    ConvStep c;
    if (!f.weight.defined()) return c;  // the step has no such conv
    c.stride = {f.stride, f.stride};
    c.padding = {f.padding, f.padding};
    c.relu = f.relu;
#if AT_MKLDNN_ENABLED()
    if (onednn) {
      c.weight = at::mkldnn_reorder_conv2d_weight(f.weight.to_mkldnn(), c.padding, c.stride, {1, 1}, 1);
      c.bias = f.bias.to_mkldnn();
      return c;
    }
#endif
    c.weight = f.weight;
    c.bias = f.bias;
    return c;
  }

  torch::Tensor conv(const torch::Tensor& x, const ConvStep& c) const {
    torch::Tensor y;
#if AT_MKLDNN_ENABLED()
    if (onednn) {
      y = at::mkldnn_convolution(x, c.weight, c.bias, c.padding, c.stride, {1, 1}, 1);
      return c.relu ? y.relu_() : y;
    }
#endif
    y = at::conv2d(x, c.weight, c.bias, c.stride, c.padding);
    return c.relu ? y.relu_() : y;
  }

  torch::Tensor backbone(const torch::Tensor& depth) const {
    torch::Tensor x = onednn ? depth.to_mkldnn() : depth;
    for (const Step& s : steps) {
      switch (s.kind) {
        case BackboneStep::Kind::kConv: x = conv(x, s.conv); break;
        case BackboneStep::Kind::kMaxPool: x = at::max_pool2d(x, {s.pool_kernel, s.pool_kernel}, {s.pool_stride, s.pool_stride},
                                                              {s.pool_padding, s.pool_padding}); break;
        case BackboneStep::Kind::kBlock: {
          auto y = conv(conv(x, s.conv), s.conv2);
          x = at::add(y, s.down.weight.defined() ? conv(x, s.down) : x).relu_();
          break;
        }
      }
    }
    return onednn ? x.to_dense() : x.contiguous();
  }

  // tokens [B*N][Cin] from features [B][Cin][N]
  void tokenize(const torch::Tensor& features, int B) {
    const int N = anchors, Ci = feature_channels;
    const float* f = features.data_ptr<float>();
    float* x = ensure(tokens, static_cast<size_t>(B) * N * Ci);
    for (int b = 0; b < B; ++b)
      for (int c = 0; c < Ci; ++c)
        for (int i = 0; i < N; ++i) x[(static_cast<long>(b) * N + i) * Ci + c] = f[(static_cast<long>(b) * Ci + c) * N + i];
  }

  void saga_head(const float* obs, int B) {
    const int N = anchors, C = config.hidden_dim, M = B * N, heads = config.heads, d = C / heads;
    float* zp = ensure(z, static_cast<size_t>(M) * C);
    proj.run(tokens.data(), M, feature_channels, zp, C, false, isa);
    if (!ppe.empty())
      for (int r = 0; r < M; ++r)
        for (int c = 0; c < C; ++c) zp[static_cast<long>(r) * C + c] += ppe[static_cast<size_t>(r % N) * C + c];
    // Z1 = Z~ + MHA(LN(Z~))
    float* tp = ensure(t, static_cast<size_t>(M) * C);
    layer_norm(zp, M, C, norm1.weight.data(), norm1.bias.data(), norm1.eps, tp);
    float* q = ensure(qkv_buf, static_cast<size_t>(M) * 3 * C);
    qkv.run(tp, M, C, q, 3 * C, false, isa);
    float* yp = ensure(y, static_cast<size_t>(M) * C);
    const int np = (N + kLanes - 1) / kLanes * kLanes;
    float* kt = ensure(scores, static_cast<size_t>(d + 1) * np);
    float* sc = kt + static_cast<long>(d) * np;
    const float scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(d)));
    for (int b = 0; b < B; ++b) {
      const float* base = q + static_cast<long>(b) * N * 3 * C;  // row i: [q (h, d) | k | v]
      for (int h = 0; h < heads; ++h)
        attention_head(base + h * d, base + C + h * d, base + 2 * C + h * d, 3 * C, N, np, d, scale, kt, sc,
                       yp + static_cast<long>(b) * N * C + h * d, C);
    }
    float* op = ensure(tmp, static_cast<size_t>(M) * C);
    attn_out.run(yp, M, C, op, C, false, isa);
    for (long i = 0; i < static_cast<long>(M) * C; ++i) zp[i] += op[i];
    // [gamma, beta] = MLP(o); Z2 = LN(Z1) (1 + tanh gamma) + beta
    float* hp = ensure(hidden, static_cast<size_t>(B) * config.modulation_hidden);
    mod0.run(obs, B, 9, hp, config.modulation_hidden, true, isa);
    float* g = ensure(gb, static_cast<size_t>(B) * 2 * C);
    mod2.run(hp, B, config.modulation_hidden, g, 2 * C, false, isa);
    layer_norm(zp, M, C, norm2.weight.data(), norm2.bias.data(), norm2.eps, tp);
    for (int b = 0; b < B; ++b) {
      float* gamma = g + static_cast<long>(b) * 2 * C;  // becomes 1 + tanh(gamma), once per sample
      const float* beta = gamma + C;
      for (int c = 0; c < C; ++c) gamma[c] = 1.0f + std::tanh(gamma[c]);
      for (int i = 0; i < N; ++i) {
        float* row = tp + (static_cast<long>(b) * N + i) * C;
        for (int c = 0; c < C; ++c) row[c] = row[c] * gamma[c] + beta[c];
      }
    }
    head.run(tp, M, C, ensure(raw, static_cast<size_t>(M) * 10), 10, false, isa);
  }

  void yopo_head(const float* obs, int B) {
    const int N = anchors, F = config.yopo_feature_dim, H = config.yopo_hidden, M = B * N, W = F + 9;
    float* x2 = ensure(t, static_cast<size_t>(M) * W);
    yproj.run(tokens.data(), M, feature_channels, x2, W, false, isa);
    // The observation's three vectors rotated into each anchor's frame: x_p = R_bp^T x_b.
    for (int b = 0; b < B; ++b)
      for (int n = 0; n < N; ++n) {
        float* dst = x2 + (static_cast<long>(b) * N + n) * W + F;
        const float* R = R_bp.data() + static_cast<size_t>(n) * 9;
        for (int k = 0; k < 3; ++k)
          for (int i = 0; i < 3; ++i) {
            float s = 0.0f;
            for (int j = 0; j < 3; ++j) s += R[j * 3 + i] * obs[b * 9 + k * 3 + j];
            dst[k * 3 + i] = s;
          }
      }
    float* h1 = ensure(z, static_cast<size_t>(M) * H);
    float* h2 = ensure(y, static_cast<size_t>(M) * H);
    mlp0.run(x2, M, W, h1, H, true, isa);
    mlp2.run(h1, M, H, h2, H, true, isa);
    mlp4.run(h2, M, H, ensure(raw, static_cast<size_t>(M) * 10), 10, false, isa);
  }
};

InferenceNet::InferenceNet(PlannerNetImpl& net) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = net.config();
  m.anchors = m.config.lattice.rows * m.config.lattice.cols;
  m.feature_channels = net.backbone()->out_channels();
  m.isa = kernels::best_isa();
#if AT_MKLDNN_ENABLED()
  m.onednn = at::hasMKLDNN();
#endif
  torch::NoGradGuard no_grad;
  for (const BackboneStep& s : net.backbone()->folded()) {
    m.steps.push_back(Impl::Step{s.kind, m.prepare(s.conv), m.prepare(s.conv2), m.prepare(s.down), s.pool_kernel,
                                 s.pool_stride, s.pool_padding});
  }
  const auto params = net.named_parameters();
  const auto buffers = net.named_buffers();
  if (m.config.use_attention()) {
    const std::string p = "saga_head.";
    m.proj = packed(params, p + "proj");
    m.qkv = packed(params, p + "attention.qkv");
    m.attn_out = packed(params, p + "attention.out");
    m.mod0 = packed(params, p + "modulation.0");
    m.mod2 = packed(params, p + "modulation.2");
    m.head = packed(params, p + "head");
    for (Norm* n : {&m.norm1, &m.norm2}) {
      const std::string name = p + (n == &m.norm1 ? "norm1" : "norm2");
      n->weight = values(params, name + ".weight");
      n->bias = values(params, name + ".bias");
      for (const auto& item : net.named_modules())
        if (item.key() == name) n->eps = item.value()->as<torch::nn::LayerNormImpl>()->options.eps();
    }
    if (m.config.use_ppe()) {
      // W_pe a_i + b_pe for each anchor's (yaw, pitch): a constant of the model.
      const kernels::PackedLinear pe = packed(params, p + "ppe");
      const std::vector<float> angles = values(buffers, p + "anchor_angles");
      m.ppe.resize(static_cast<size_t>(m.anchors) * m.config.hidden_dim);
      pe.run(angles.data(), m.anchors, 2, m.ppe.data(), m.config.hidden_dim, false, kernels::Isa::kScalar);
    }
  } else {
    const std::string p = "yopo_head.";
    m.yproj = packed(params, p + "proj");
    m.mlp0 = packed(params, p + "mlp.0");
    m.mlp2 = packed(params, p + "mlp.2");
    m.mlp4 = packed(params, p + "mlp.4");
    m.R_bp = values(buffers, p + "R_bp");
  }
}

InferenceNet::~InferenceNet() = default;
InferenceNet::InferenceNet(InferenceNet&&) noexcept = default;
InferenceNet& InferenceNet::operator=(InferenceNet&&) noexcept = default;

const ModelConfig& InferenceNet::config() const { return impl_->config; }

std::string InferenceNet::describe() const {
  const Impl& m = *impl_;
  int convs = 0;
  for (const Impl::Step& s : m.steps)
    for (const ConvStep* c : {&s.conv, &s.conv2, &s.down}) convs += c->weight.defined();
  return std::string("backbone: ") + (m.onednn ? "oneDNN (weights reordered once, blocked layout throughout)" : "at::conv2d") +
         ", " + std::to_string(convs) + " convs with batch-norm folded; head: " + kernels::to_string(m.isa) +
         " packed kernels";
}

InferenceOutput InferenceNet::run(const torch::Tensor& depth, const float* obs) {
  Impl& m = *impl_;
  c10::InferenceMode inference;
  const int B = static_cast<int>(depth.size(0));
  const torch::Tensor input = depth.is_contiguous() ? depth : depth.contiguous();
  const torch::Tensor features = m.backbone(input);
  m.tokenize(features, B);
  if (m.config.use_attention()) {
    m.saga_head(obs, B);
  } else {
    m.yopo_head(obs, B);
  }
  const int N = m.anchors, M = B * N;
  float* u = ensure(m.u, static_cast<size_t>(M) * 9);
  float* s = ensure(m.score, static_cast<size_t>(M));
  for (int r = 0; r < M; ++r) {
    const float* raw = m.raw.data() + static_cast<long>(r) * 10;
    for (int k = 0; k < 9; ++k) u[r * 9 + k] = std::tanh(raw[k]);
    s[r] = softplus(raw[9]);
  }
  return {u, s, B, N};
}

NetOutput InferenceNet::forward(const torch::Tensor& depth, const torch::Tensor& obs) {
  const ModelConfig& c = impl_->config;
  if (depth.dim() != 4 || depth.size(1) != 1 || depth.size(2) != c.input_height || depth.size(3) != c.input_width)
    throw error("network input must be [B, 1, ", c.input_height, ", ", c.input_width, "], got ", depth.sizes());
  if (obs.dim() != 2 || obs.size(0) != depth.size(0) || obs.size(1) != 9)
    throw error("network observation must be [B, 9] with B = ", depth.size(0), ", got ", obs.sizes());
  if (!depth.device().is_cpu() || !obs.device().is_cpu())
    throw error("the inference form runs on the CPU; got tensors on ", depth.device(), " and ", obs.device());
  const auto d = depth.to(torch::kFloat32).contiguous();
  const auto o = obs.to(torch::kFloat32).contiguous();
  const InferenceOutput out = run(d, o.data_ptr<float>());
  const long B = out.batch, N = out.anchors;
  NetOutput r;
  r.u = torch::from_blob(const_cast<float*>(out.u), {B, N, 9}, torch::kFloat32).clone();
  r.score = torch::from_blob(const_cast<float*>(out.score), {B, N}, torch::kFloat32).clone();
  return r;
}

}  // namespace saga::model
