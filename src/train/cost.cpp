#include "saga/train/cost.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga::train {

namespace F = torch::nn::functional;

EsdfBank::EsdfBank(const std::vector<world::EsdfGrid>& grids, bool fused) : fused_(fused) {
  if (grids.empty()) throw error("ESDF bank needs at least one grid");
  std::vector<int64_t> offsets;
  int64_t offset = 0;
  for (const auto& g : grids) offset += static_cast<int64_t>(g.data().size());
  values_ = torch::empty({offset}, torch::kFloat32);  // every grid's values, copied once
  offset = 0;
  origins_ = torch::empty({static_cast<int64_t>(grids.size()), 3}, torch::kFloat32);
  dims_ = torch::empty({static_cast<int64_t>(grids.size()), 3}, torch::kInt64);
  resolution_ = torch::empty({static_cast<int64_t>(grids.size())}, torch::kFloat32);
  for (size_t m = 0; m < grids.size(); ++m) {
    const auto& g = grids[m];
    std::copy(g.data().begin(), g.data().end(), values_.data_ptr<float>() + offset);
    offsets.push_back(offset);
    offset += static_cast<int64_t>(g.data().size());
    for (int k = 0; k < 3; ++k) {
      origins_[m][k] = static_cast<float>(g.origin()(k));
      dims_[m][k] = g.dims()(k);
    }
    resolution_[m] = static_cast<float>(g.resolution());
  }
  offsets_ = torch::tensor(offsets, torch::kInt64);
}

EsdfBank::EsdfBank(const EsdfBank& a, const EsdfBank& b)
    : values_(torch::cat({a.values_, b.values_})),
      offsets_(torch::cat({a.offsets_, b.offsets_ + a.values_.size(0)})),
      origins_(torch::cat({a.origins_, b.origins_})),
      dims_(torch::cat({a.dims_, b.dims_})),
      resolution_(torch::cat({a.resolution_, b.resolution_})),
      fused_(a.fused_) {}

// The trilinear lookup of EsdfBank::sample_reference in one loop per point, its gradient in the
// points computed beside the value (what autograd took 8 gathers, their weights and a scatter
// for): forward saves d value / d point, backward scales it.
struct EsdfSampleFunction : public torch::autograd::Function<EsdfSampleFunction> {
  template <class T>
  static void run(const EsdfBank& bank, const torch::Tensor& points, const torch::Tensor& map_index, torch::Tensor& out,
                  torch::Tensor& grad) {
    const std::int64_t B = points.size(0), M = points.size(1);
    const T* p = points.data_ptr<T>();
    const std::int64_t* mi = map_index.data_ptr<std::int64_t>();
    const float* values = bank.values_.data_ptr<float>();
    const float* origins = bank.origins_.data_ptr<float>();
    const float* resolution = bank.resolution_.data_ptr<float>();
    const std::int64_t* dims = bank.dims_.data_ptr<std::int64_t>();
    const std::int64_t* offsets = bank.offsets_.data_ptr<std::int64_t>();
    T* o = out.data_ptr<T>();
    T* gr = grad.data_ptr<T>();
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t m = mi[b];
      if (m < 0 || m >= bank.size()) throw error("ESDF bank: map index ", m, " outside [0, ", bank.size(), ")");
      const T res = static_cast<T>(resolution[m]);
      const std::int64_t n[3] = {dims[3 * m], dims[3 * m + 1], dims[3 * m + 2]};
      const float* v = values + offsets[m];
      for (std::int64_t k = 0; k < M; ++k) {
        const T* x = p + 3 * (b * M + k);
        std::int64_t i[3];
        T f[3];
        bool inside[3];
        for (int a = 0; a < 3; ++a) {
          const T hi = static_cast<T>(n[a] - 1);
          T g = (x[a] - static_cast<T>(origins[3 * m + a])) / res;
          inside[a] = g > T(0) && g < hi;  // clamped onto the grid: no gradient along this axis
          g = std::max(std::min(g, hi), T(0));
          i[a] = std::min(static_cast<std::int64_t>(std::floor(g)), n[a] - 2);
          f[a] = g - static_cast<T>(i[a]);
        }
        T value = 0, dfx = 0, dfy = 0, dfz = 0;
        for (int c = 0; c < 8; ++c) {
          const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
          const T c_v = static_cast<T>(v[((i[2] + dz) * n[1] + (i[1] + dy)) * n[0] + (i[0] + dx)]);
          const T wx = dx ? f[0] : 1 - f[0], wy = dy ? f[1] : 1 - f[1], wz = dz ? f[2] : 1 - f[2];
          value = value + c_v * wx * wy * wz;
          dfx += (dx ? c_v : -c_v) * wy * wz;
          dfy += (dy ? c_v : -c_v) * wx * wz;
          dfz += (dz ? c_v : -c_v) * wx * wy;
        }
        o[b * M + k] = value;
        T* gk = gr + 3 * (b * M + k);
        gk[0] = inside[0] ? dfx / res : T(0);
        gk[1] = inside[1] ? dfy / res : T(0);
        gk[2] = inside[2] ? dfz / res : T(0);
      }
    }
  }

  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& points,
                               const torch::Tensor& map_index, const EsdfBank* bank) {
    const auto pts = points.contiguous();
    const auto idx = map_index.to(torch::kInt64).contiguous();
    auto out = torch::empty({pts.size(0), pts.size(1)}, pts.options());
    auto grad = torch::empty_like(pts);
    if (pts.scalar_type() == torch::kFloat32) {
      run<float>(*bank, pts, idx, out, grad);
    } else if (pts.scalar_type() == torch::kFloat64) {
      run<double>(*bank, pts, idx, out, grad);
    } else {
      throw error("ESDF bank: points must be float32 or float64, got ", pts.scalar_type());
    }
    ctx->save_for_backward({grad});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    const auto grad = ctx->get_saved_variables()[0];
    return {grad_out[0].unsqueeze(2) * grad, torch::Tensor(), torch::Tensor()};
  }
};

torch::Tensor EsdfBank::sample(const torch::Tensor& points, const torch::Tensor& map_index) const {
  if (points.dim() != 3 || points.size(2) != 3 || map_index.dim() != 1 || map_index.size(0) != points.size(0))
    throw error("ESDF bank: sample expects points [B, M, 3] and map indices [B], got ", points.sizes(), " and ",
                map_index.sizes());
  if (!fused_ || !points.device().is_cpu()) return sample_reference(points, map_index);
  return EsdfSampleFunction::apply(points, map_index, this);
}

torch::Tensor EsdfBank::sample_reference(const torch::Tensor& points, const torch::Tensor& map_index) const {
  const auto org = origins_.index_select(0, map_index).unsqueeze(1);        // [B, 1, 3]
  const auto res = resolution_.index_select(0, map_index).view({-1, 1, 1});  // [B, 1, 1]
  const auto dims = dims_.index_select(0, map_index).unsqueeze(1);           // [B, 1, 3]
  const auto off = offsets_.index_select(0, map_index).unsqueeze(1);         // [B, 1]
  const auto hi = (dims - 1).to(torch::kFloat32);
  auto g = (points - org) / res;
  g = torch::maximum(torch::minimum(g, hi), torch::zeros_like(hi));  // clamp onto the grid
  const auto i0 = torch::minimum(g.detach().floor().to(torch::kInt64), dims - 2);
  const auto f = g - i0.to(torch::kFloat32);  // [B, M, 3], carries the gradient
  const auto nx = dims.select(2, 0), ny = dims.select(2, 1);
  const auto ix = i0.select(2, 0), iy = i0.select(2, 1), iz = i0.select(2, 2);
  const auto fx = f.select(2, 0), fy = f.select(2, 1), fz = f.select(2, 2);
  torch::Tensor out = torch::zeros_like(fx);
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const auto idx = off + ((iz + dz) * ny + (iy + dy)) * nx + (ix + dx);
    const auto v = values_.take(idx);
    out = out + v * (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz);
  }
  return out;
}

TerminalStates decode_batch(const torch::Tensor& u, const LatticeConfig& lattice, const MotionLimits& limits) {
  const AnchorLattice l(lattice);
  const int N = l.size();
  if (u.dim() != 3 || u.size(1) != N || u.size(2) != 9)
    throw error("decode_batch expects [B, ", N, ", 9], got ", u.sizes());
  // The anchors' angles and frames as three small tensors of u's type, made from plain arrays
  // (element-wise tensor writes cost some 3,000 dispatched operations a step).
  std::vector<double> yaw_v(N), pitch_v(N), R_v(9 * static_cast<size_t>(N));
  for (int i = 0; i < N; ++i) {
    yaw_v[i] = l.anchor(i).yaw_rad;
    pitch_v[i] = l.anchor(i).pitch_rad;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R_v[9 * i + 3 * r + c] = l.anchor(i).R_bp(r, c);
  }
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  // Copies: for a float64 u, to() would return the view of the arrays, which the backward keeps.
  const auto yaw0 = torch::from_blob(yaw_v.data(), {N}, f64).to(u.options(), false, /*copy=*/true);
  const auto pitch0 = torch::from_blob(pitch_v.data(), {N}, f64).to(u.options(), false, /*copy=*/true);
  const auto R = torch::from_blob(R_v.data(), {N, 3, 3}, f64).to(u.options(), false, /*copy=*/true);
  const auto yaw = yaw0.unsqueeze(0) + u.select(2, 0) * deg2rad(lattice.refine_yaw_deg);
  const auto pitch = pitch0.unsqueeze(0) + u.select(2, 1) * deg2rad(lattice.refine_pitch_deg);
  const auto r = (u.select(2, 2) + 1.0) * lattice.radius_m;
  TerminalStates s;
  s.position = torch::stack({r * torch::cos(pitch) * torch::cos(yaw), r * torch::cos(pitch) * torch::sin(yaw),
                             r * torch::sin(pitch)}, 2);
  s.velocity = torch::einsum("nij,bnj->bni", {R, u.narrow(2, 3, 3) * limits.max_speed_mps});
  s.acceleration = torch::einsum("nij,bnj->bni", {R, u.narrow(2, 6, 3) * limits.max_accel_mps2});
  return s;
}

torch::Tensor quintic_coefficients(const torch::Tensor& v0, const torch::Tensor& a0, const TerminalStates& end,
                                   double T) {
  const auto v0e = v0.unsqueeze(1).expand_as(end.velocity), a0e = a0.unsqueeze(1).expand_as(end.acceleration);
  const auto& dp = end.position;  // the trajectory starts at the body origin
  const auto& v1 = end.velocity;
  const auto& a1 = end.acceleration;
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const auto c0 = torch::zeros_like(dp);
  const auto c3 = (20.0 * dp - (8.0 * v1 + 12.0 * v0e) * T - (3.0 * a0e - a1) * T2) / (2.0 * T3);
  const auto c4 = (-30.0 * dp + (14.0 * v1 + 16.0 * v0e) * T + (3.0 * a0e - 2.0 * a1) * T2) / (2.0 * T4);
  const auto c5 = (12.0 * dp - 6.0 * (v1 + v0e) * T + (a1 - a0e) * T2) / (2.0 * T5);
  return torch::stack({c0, v0e, 0.5 * a0e, c3, c4, c5}, 3);  // [B, N, 3, 6]
}

torch::Tensor squared_derivative_integral(const torch::Tensor& coeffs, double T, int order) {
  const int L = 6 - order;
  std::vector<double> factor(L);
  for (int j = 0; j < L; ++j) {
    double f = 1.0;
    for (int k = 0; k < order; ++k) f *= (j + order - k);
    factor[j] = f;
  }
  auto Q = torch::empty({L, L}, torch::kFloat64);
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) Q[i][j] = std::pow(T, i + j + 1) / (i + j + 1);
  const auto fac = torch::tensor(factor, torch::kFloat64).to(coeffs.options());
  const auto d = coeffs.narrow(3, order, L) * fac;  // derivative coefficients
  return torch::einsum("bnal,lm,bnam->bn", {d, Q.to(coeffs.options()), d});
}

CostTerms trajectory_cost(const TerminalStates& end, const CostInputs& in, const EsdfBank& esdf,
                          const LatticeConfig& lattice, const MotionLimits& limits, const CostWeights& w) {
  const double T = horizon_s(lattice, limits);
  const auto coeffs = quintic_coefficients(in.velocity, in.acceleration, end, T);
  CostTerms c;
  c.smoothness = squared_derivative_integral(coeffs, T, 3);
  c.acceleration = squared_derivative_integral(coeffs, T, 2);
  // Safety: positions at t = T k / n, k = 1..n, taken to the world and looked up in the ESDF.
  const int n = w.safety_samples;
  auto basis = torch::empty({n, 6}, torch::kFloat64);
  for (int k = 0; k < n; ++k) {
    const double t = T * (k + 1) / n;
    for (int m = 0; m < 6; ++m) basis[k][m] = std::pow(t, m);
  }
  const auto pos_b = torch::einsum("bnam,km->bnka", {coeffs, basis.to(coeffs.options())});  // [B, N, n, 3]
  const auto pos_w = torch::einsum("bij,bnkj->bnki", {in.R_wb, pos_b}) + in.position.view({-1, 1, 1, 3});
  const auto B = pos_w.size(0), N = pos_w.size(1);
  auto d = esdf.sample(pos_w.reshape({B, N * n, 3}), in.map_index).view({B, N, n});
  if (w.ceiling_m > 0.0) d = torch::minimum(d, w.ceiling_m - pos_w.select(3, 2));  // the virtual ceiling
  c.safety = torch::exp(-(d - w.safety_d0_m) / w.safety_sigma_m).mean(2);
  // Goal: progress along the goal direction against the distance to the goal.
  const auto gn = in.goal.norm(2, 1, /*keepdim=*/true);          // [B, 1]
  const auto g_hat = (in.goal / gn).unsqueeze(1);                // [B, 1, 3]
  const auto proj = (end.position * g_hat).sum(2);               // [B, N]
  c.goal = F::smooth_l1_loss(proj, gn.expand_as(proj), F::SmoothL1LossFuncOptions().reduction(torch::kNone));
  // YOPO's lateral part: the end's plain distance from the start-goal line, w_l of it inside w_g.
  // The norm's gradient at 0 is undefined: a floor under the squared length keeps it finite.
  const auto off = end.position - proj.unsqueeze(2) * g_hat;  // [B, N, 3]
  c.goal_lateral = off.square().sum(2).clamp_min(1e-12).sqrt();
  c.total = w.smoothness * c.smoothness + w.safety * c.safety +
            w.goal * (c.goal + w.goal_lateral * c.goal_lateral) + w.acceleration * c.acceleration;
  if (w.barrier > 0.0) {  // this project's barrier on the closest sample (off in the paper's objective)
    c.barrier = torch::relu(w.barrier_m - std::get<0>(d.min(2))).div(w.barrier_m).square();
    c.total = c.total + w.barrier * c.barrier;
  } else {
    c.barrier = torch::zeros_like(c.total);
  }
  return c;
}

torch::Tensor collision_first_target(const torch::Tensor& cost, const torch::Tensor& clearance, double collision_m) {
  torch::NoGradGuard no_grad;
  const auto J = cost.detach().to(torch::kFloat64);
  const auto collided = (clearance.detach() <= collision_m).to(torch::kFloat64);
  const auto ceiling = std::get<0>(J.max(1, /*keepdim=*/true)) + 1.0;  // [B, 1]: above every J of the sample
  return (J + ceiling * collided).argmin(1);
}

torch::Tensor collision_first_loss(const torch::Tensor& score, const torch::Tensor& cost, const torch::Tensor& clearance,
                                   double collision_m) {
  if (score.dim() != 2 || cost.sizes() != score.sizes() || clearance.sizes() != score.sizes())
    throw error("collision_first_loss expects scores, costs and clearances of one shape [B, N], got ", score.sizes(),
                ", ", cost.sizes(), " and ", clearance.sizes());
  return F::cross_entropy(-score, collision_first_target(cost, clearance, collision_m));
}

LossTerms planner_loss(const torch::Tensor& u, const torch::Tensor& score, const CostInputs& in,
                       const EsdfBank& esdf, const LatticeConfig& lattice, const MotionLimits& limits,
                       const CostWeights& w) {
  const CostTerms c = trajectory_cost(decode_batch(u, lattice, limits), in, esdf, lattice, limits, w);
  LossTerms l;
  l.traj = c.total.mean();
  const auto J = c.total.detach();
  if (w.score_objective == "regression") {  // the paper's
    l.score = F::smooth_l1_loss(score, J, F::SmoothL1LossFuncOptions().reduction(torch::kMean));
  } else {
    l.score = collision_first_loss(score, J, candidate_clearance(u, in, esdf, lattice, limits), w.score_collision_m);
    if (w.score_objective == "both")
      l.score = l.score + F::smooth_l1_loss(score, J, F::SmoothL1LossFuncOptions().reduction(torch::kMean));
    else if (w.score_objective != "collision_first")
      throw error("cost.score_objective must be regression, collision_first or both, got '", w.score_objective, "'");
  }
  l.loss = w.traj * l.traj + w.score * l.score;
  if (w.score_ranking > 0.0) {  // this project's listwise ranking term (off in the paper's objective)
    const auto target = torch::softmax(-c.total.detach() / w.ranking_temperature, 1);
    const auto log_q = torch::log_softmax(-score / w.ranking_temperature, 1);
    l.ranking = -(target * log_q).sum(1).mean();
    l.loss = l.loss + w.score_ranking * l.ranking;
  } else {
    l.ranking = torch::zeros({}, score.options());
  }
  l.smoothness = c.smoothness.mean().detach();
  l.acceleration = c.acceleration.mean().detach();
  l.safety = c.safety.mean().detach();
  l.goal = c.goal.mean().detach();
  l.cost = c.total.detach();
  return l;
}

RankingCounts& RankingCounts::operator+=(const RankingCounts& o) {
  samples += o.samples;
  top1 += o.top1;
  top3 += o.top3;
  regret_sum += o.regret_sum;
  checked += o.checked;
  safe_available += o.safe_available;
  safe_choice += o.safe_choice;
  collision_choice += o.collision_choice;
  best_j_unsafe += o.best_j_unsafe;
  return *this;
}

RankingCounts ranking_counts(const torch::Tensor& score, const torch::Tensor& cost, const torch::Tensor& clearance,
                             double collision_m) {
  if (score.dim() != 2 || cost.sizes() != score.sizes())
    throw error("ranking_counts expects scores and costs of one shape [B, N], got ", score.sizes(), " and ", cost.sizes());
  if (clearance.defined() && clearance.sizes() != score.sizes())
    throw error("ranking_counts expects clearances of the scores' shape ", score.sizes(), ", got ", clearance.sizes());
  const auto J = cost.detach().to(torch::kFloat64);
  const auto choice = std::get<1>(score.detach().min(1, /*keepdim=*/true));  // [B, 1]
  const auto chosen = J.gather(1, choice);                                     // [B, 1]
  const auto rank = (J < chosen).sum(1);                                       // [B]
  RankingCounts r;
  r.samples = score.size(0);
  r.top1 = (rank == 0).sum().item<std::int64_t>();
  r.top3 = (rank < 3).sum().item<std::int64_t>();
  r.regret_sum = (chosen.squeeze(1) - std::get<0>(J.min(1))).sum().item<double>();
  if (clearance.defined()) {
    const auto safe = clearance.detach() > collision_m;            // [B, N]
    const auto any = safe.any(1);                                   // [B]
    const auto chosen_safe = safe.gather(1, choice).squeeze(1);     // [B]
    const auto best_safe = safe.gather(1, std::get<1>(J.min(1, /*keepdim=*/true))).squeeze(1);
    r.checked = score.size(0);
    r.safe_available = any.sum().item<std::int64_t>();
    r.safe_choice = (any & chosen_safe).sum().item<std::int64_t>();
    r.collision_choice = r.safe_available - r.safe_choice;
    r.best_j_unsafe = (any & best_safe.logical_not()).sum().item<std::int64_t>();
  }
  return r;
}

torch::Tensor candidate_clearance(const torch::Tensor& u, const CostInputs& in, const EsdfBank& esdf,
                                  const LatticeConfig& lattice, const MotionLimits& limits, int samples) {
  if (samples < 1) throw error("candidate_clearance needs at least one sample, got ", samples);
  torch::NoGradGuard no_grad;
  const double T = horizon_s(lattice, limits);
  const auto coeffs = quintic_coefficients(in.velocity, in.acceleration, decode_batch(u.detach(), lattice, limits), T);
  auto basis = torch::empty({samples + 1, 6}, torch::kFloat64);
  for (int k = 0; k <= samples; ++k) {
    const double t = T * k / samples;
    for (int m = 0; m < 6; ++m) basis[k][m] = std::pow(t, m);
  }
  const auto pos_b = torch::einsum("bnam,km->bnka", {coeffs, basis.to(coeffs.options())});  // [B, N, K, 3]
  const auto pos_w = torch::einsum("bij,bnkj->bnki", {in.R_wb, pos_b}) + in.position.view({-1, 1, 1, 3});
  const auto B = pos_w.size(0), N = pos_w.size(1);
  const auto d = esdf.sample(pos_w.reshape({B, N * (samples + 1), 3}), in.map_index).view({B, N, samples + 1});
  return std::get<0>(d.min(2));
}

}  // namespace saga::train
