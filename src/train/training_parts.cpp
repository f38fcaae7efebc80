#include "training_parts.hpp"

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/parallel.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/model_file.hpp"

namespace saga::train::detail {

Batch allocate_batch(int count, int height, int width) {
  Batch b;
  b.depth = torch::empty({count, 1, height, width}, torch::kFloat32);
  b.obs = torch::empty({count, 9}, torch::kFloat32);
  b.in.velocity = torch::empty({count, 3}, torch::kFloat32);
  b.in.acceleration = torch::empty({count, 3}, torch::kFloat32);
  b.in.goal = torch::empty({count, 3}, torch::kFloat32);
  b.in.R_wb = torch::empty({count, 3, 3}, torch::kFloat32);
  b.in.position = torch::empty({count, 3}, torch::kFloat32);
  b.in.map_index = torch::empty({count}, torch::kInt64);
  return b;
}

void fill_slot(Batch& b, int k, const float* depth_m, const Pose& pose, const MotionSample& m, std::int64_t map_index,
               const model::ModelConfig& mc) {
  const int H = static_cast<int>(b.depth.size(2)), W = static_cast<int>(b.depth.size(3));
  model::depth_into_tensor(depth_m, W, H, mc.max_depth_m, b.depth.data_ptr<float>() + static_cast<size_t>(k) * H * W);
  const Observation o = normalize_observation(m.velocity_body, m.accel_body, m.goal_body, mc.limits, mc.goal_scale_m);
  const Mat3 R = world_from_body(pose);
  float* v = b.in.velocity.data_ptr<float>() + 3 * k;
  float* a = b.in.acceleration.data_ptr<float>() + 3 * k;
  float* g = b.in.goal.data_ptr<float>() + 3 * k;
  float* p = b.in.position.data_ptr<float>() + 3 * k;
  float* r = b.in.R_wb.data_ptr<float>() + 9 * k;
  for (int j = 0; j < 3; ++j) {
    v[j] = static_cast<float>(m.velocity_body(j));
    a[j] = static_cast<float>(m.accel_body(j));
    g[j] = static_cast<float>(m.goal_body(j));
    p[j] = static_cast<float>(pose.position(j));
    for (int i = 0; i < 3; ++i) r[3 * j + i] = static_cast<float>(R(j, i));
  }
  float* ob = b.obs.data_ptr<float>() + 9 * k;
  for (int j = 0; j < 9; ++j) ob[j] = static_cast<float>(o(j));
  b.in.map_index.data_ptr<std::int64_t>()[k] = map_index;
}

Batch make_batch(const Dataset& ds, const std::vector<std::int64_t>& order, std::int64_t first, int count,
                 std::uint64_t aug_seed, const model::ModelConfig& mc, const AugmentConfig& aug, bool sensed_depth) {
  Batch b = allocate_batch(count, ds.height(), ds.width());
  for (int k = 0; k < count; ++k) {
    const std::int64_t idx = order[static_cast<size_t>(first + k)];
    Sample s = ds.sample(idx);
    const std::uint64_t seed = derive_seed(aug_seed, static_cast<std::uint64_t>(idx));
    Rng rng(seed);
    const MotionSample m = draw_motion(rng, s.pose, mc.limits, aug);
    if (sensed_depth) sense_depth(s.depth, ds.width(), ds.height(), aug, seed);
    fill_slot(b, k, s.depth.data(), s.pose, m, s.map, mc);
  }
  return b;
}

namespace {
// The loader shares the cores with the step's LibTorch threads, which wait for one another at
// every parallel region: where the loader takes a core from one of them, all of them wait. At a
// lower priority it runs in the gaps instead (docs/performance.md).
void lower_thread_priority() {
#if defined(__linux__)
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);  // failure is harmless
#endif
}
}  // namespace

Loader::Loader(std::function<Batch(std::int64_t)> make, std::int64_t first, std::int64_t last)
    : make_(std::move(make)), thread_([this, first, last] { run(first, last); }) {}

Loader::~Loader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

Batch Loader::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return !queue_.empty() || !error_.empty(); });
  if (!error_.empty()) throw Error(error_);
  Batch b = std::move(queue_.front());
  queue_.pop_front();
  cv_.notify_all();
  return b;
}

void Loader::run(std::int64_t first, std::int64_t last) {
  lower_thread_priority();
  for (std::int64_t s = first; s < last; ++s) {
    Batch b;
    try {
      b = make_(s);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      cv_.notify_all();
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return queue_.size() < 4 || stop_; });
    if (stop_) return;
    queue_.push_back(std::move(b));
    cv_.notify_all();
  }
}

void Averages::add(const LossTerms& l, const torch::Tensor& predicted, int count, const torch::Tensor& clearance) {
  ranking += ranking_counts(predicted, l.cost, clearance);
  loss += l.loss.item<double>() * count;
  traj += l.traj.item<double>() * count;
  score += l.score.item<double>() * count;
  smooth += l.smoothness.item<double>() * count;
  safe += l.safety.item<double>() * count;
  goal += l.goal.item<double>() * count;
  acc += l.acceleration.item<double>() * count;
  n += count;
}

std::string Averages::csv() const {
  std::ostringstream os;
  os.precision(8);
  const double k = n > 0 ? 1.0 / n : 0.0;
  os << n << "," << loss * k << "," << traj * k << "," << score * k << "," << smooth * k << "," << safe * k << ","
     << goal * k << "," << acc * k << "," << ranking.top1_rate() << "," << ranking.top3_rate() << ","
     << ranking.mean_regret() << ",";
  if (ranking.checked > 0) os << ranking.safe_choice_rate() << "," << ranking.collision_choice_rate();
  else os << ",";
  return os.str();
}

const char* const kCsvHeader =
    "epoch,step,split,samples,loss,traj,score,smoothness,safety,goal,acceleration,top1,top3,regret,safe_choice,"
    "collision_choice,samples_per_s,elapsed_s";

std::int64_t usable_samples(const Dataset& ds, const TrainConfig& tc) {
  return tc.max_samples > 0 ? std::min(tc.max_samples, ds.size()) : ds.size();
}

int use_threads(const TrainConfig& tc) {
  // 0: every core but one, which the batch loader takes (on 2 cores one LibTorch thread beside the
  // loader trains faster than two sharing their cores with it: docs/performance.md).
  const int threads = tc.threads == 0 ? std::max(1, resolve_threads(0) - 1) : resolve_threads(tc.threads);
  torch::set_num_threads(threads);
  return threads;
}

std::vector<std::int64_t> Share::of(const std::vector<std::int64_t>& samples) const {
  if (count == 1) return samples;
  std::vector<std::int64_t> mine;
  for (size_t i = static_cast<size_t>(index); i < samples.size(); i += static_cast<size_t>(count)) mine.push_back(samples[i]);
  return mine;
}

Split split_samples(std::int64_t N, const TrainConfig& tc) {
  std::vector<std::int64_t> perm(static_cast<size_t>(N));
  std::iota(perm.begin(), perm.end(), 0);
  Rng rng(derive_seed(tc.seed, 7));
  for (std::int64_t i = N - 1; i > 0; --i) std::swap(perm[i], perm[rng.below(static_cast<std::uint64_t>(i + 1))]);
  const std::int64_t n_val = std::max<std::int64_t>(1, std::llround(N * tc.val_fraction));
  return {std::vector<std::int64_t>(perm.begin(), perm.begin() + n_val),
          std::vector<std::int64_t>(perm.begin() + n_val, perm.end())};
}

Averages evaluate_batches(model::PlannerNet& net, std::int64_t batches, const std::function<Batch(std::int64_t)>& make,
                          const model::ModelConfig& mc, const CostWeights& w) {
  torch::NoGradGuard no_grad;
  const bool training = net->is_training();
  net->eval();
  Averages a;
  for (std::int64_t i = 0; i < batches; ++i) {
    const Batch b = make(i);
    const model::NetOutput out = net->forward(b.depth, b.obs);
    const auto clearance = candidate_clearance(out.u, b.in, *b.esdf, mc.lattice, mc.limits);
    a.add(planner_loss(out.u, out.score, b.in, *b.esdf, mc.lattice, mc.limits, w), out.score,
          static_cast<int>(b.depth.size(0)), clearance);
  }
  net->train(training);
  return a;
}

Averages evaluate_on(model::PlannerNet& net, const Dataset& ds, const std::vector<std::int64_t>& samples,
                     const std::shared_ptr<const EsdfBank>& bank, const model::ModelConfig& mc, const TrainConfig& tc,
                     const CostWeights& w, const AugmentConfig& aug) {
  const std::int64_t n = static_cast<std::int64_t>(samples.size());
  const std::int64_t B = tc.batch_size;
  return evaluate_batches(net, (n + B - 1) / B, [&](std::int64_t i) {
    const int count = static_cast<int>(std::min<std::int64_t>(B, n - i * B));
    Batch b = make_batch(ds, samples, i * B, count, derive_seed(tc.seed, 999), mc, aug);
    b.esdf = bank;
    return b;
  }, mc, w);
}

void init_weights(model::PlannerNet& net, const std::string& path) {
  const model::LoadedModel from = model::load_model(path);
  model::ModelConfig theirs = from.net->config();
  theirs.seed = net->config().seed;
  if (theirs.to_yaml() != net->config().to_yaml())
    throw error("train.init_from: model file '", path, "' has another architecture:\n", from.net->config().to_yaml(),
                "\nthis run builds\n", net->config().to_yaml());
  torch::NoGradGuard no_grad;
  const auto params = from.net->named_parameters(), buffers = from.net->named_buffers();
  for (auto& p : net->named_parameters()) p.value().copy_(params[p.key()]);
  for (auto& b : net->named_buffers()) b.value().copy_(buffers[b.key()]);
}

void save_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const RunPosition& at,
                     const std::string& objective, const std::string& path, const std::string& log) {
  torch::serialize::OutputArchive a;
  torch::serialize::OutputArchive w, o;
  net->save(w);
  opt.save(o);
  a.write("net", w);
  a.write("optimizer", o);
  a.write("epoch", c10::IValue(static_cast<int64_t>(at.epoch)));
  a.write("step_in_epoch", c10::IValue(static_cast<int64_t>(at.step_in_epoch)));
  a.write("global_step", c10::IValue(static_cast<int64_t>(at.global_step)));
  a.write("elapsed_s", c10::IValue(at.elapsed_s));
  a.write("config", c10::IValue(net->config().to_yaml()));
  a.write("objective", c10::IValue(objective));
  if (!log.empty()) {  // deflated: a 50-epoch run's log is a megabyte of text, a tenth of that packed
    uLongf packed_size = compressBound(static_cast<uLong>(log.size()));
    std::string packed(packed_size, '\0');
    if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size, reinterpret_cast<const Bytef*>(log.data()),
                  static_cast<uLong>(log.size()), Z_BEST_COMPRESSION) != Z_OK)
      throw error("checkpoint '", path, "': the log could not be packed");
    packed.resize(packed_size);
    a.write("log_deflated", c10::IValue(packed));
    a.write("log_bytes", c10::IValue(static_cast<int64_t>(log.size())));
  }
  const std::string tmp = path + ".tmp";
  a.save_to(tmp);
  std::filesystem::rename(tmp, path);
}

namespace {

RunPosition load_checkpoint_from(model::PlannerNet& net, torch::optim::AdamW& opt, const std::string& objective,
                                 const std::string& path) {
  model::check_archive_integrity(path, "checkpoint");
  torch::serialize::InputArchive a;
  try {
    a.load_from(path);
  } catch (const c10::Error& e) {
    throw error("checkpoint '", path, "' cannot be read: ", e.what_without_backtrace());
  } catch (const std::exception& e) {  // TorchScript's own parse errors are not c10::Error
    const std::string what = e.what();
    throw error("checkpoint '", path, "' cannot be read (corrupt?): ", what.substr(0, what.find('\n')));
  }
  // Each entry by name and type: a model file copied over the checkpoint, or one of another
  // build, is named as such rather than failing inside LibTorch.
  const auto value = [&](const char* key, bool (c10::IValue::*is)() const, const char* type) {
    c10::IValue v;
    if (!a.try_read(key, v) || !(v.*is)())
      throw error("checkpoint '", path, "' is not a saga training checkpoint (no ", type, " '", key,
                  "'; a model file copied over it?): use a new --out folder or remove it");
    return v;
  };
  if (value("config", &c10::IValue::isString, "text").toStringRef() != net->config().to_yaml())
    throw error("checkpoint '", path, "' was made with another model configuration; use a new --out folder");
  c10::IValue obj;
  if (a.try_read("objective", obj) && (!obj.isString() || obj.toStringRef() != objective))
    throw error("checkpoint '", path, "' was trained with other cost, augment or train settings:\n",
                obj.isString() ? obj.toStringRef() : "?", "\nthis run asks for\n", objective,
                "\npass the settings it was started with (see its manifest), or use a new --out folder");
  torch::serialize::InputArchive w, o;
  if (!a.try_read("net", w) || !a.try_read("optimizer", o))
    throw error("checkpoint '", path, "' is not a saga training checkpoint (no weights or optimiser state)");
  model::load_weights_checked(net, w, "checkpoint '" + path + "'");
  try {
    opt.load(o);
  } catch (const c10::Error& e) {
    throw error("checkpoint '", path, "': the optimiser state does not match the network: ", e.what_without_backtrace());
  }
  // The state's keys differ between LibTorch versions: each moment is checked against the
  // shapes of the parameters and for finite values, whatever its key.
  std::vector<std::vector<int64_t>> shapes;
  for (const auto& p : net->parameters()) shapes.push_back(p.sizes().vec());
  for (const auto& kv : opt.state()) {
    const auto* s = dynamic_cast<const torch::optim::AdamWParamState*>(kv.second.get());
    const auto known = [&](const torch::Tensor& t) {
      return std::find(shapes.begin(), shapes.end(), t.sizes().vec()) != shapes.end();
    };
    if (!s || !s->exp_avg().defined() || !s->exp_avg_sq().defined() || !known(s->exp_avg()) ||
        !known(s->exp_avg_sq()) || !torch::isfinite(s->exp_avg()).all().item<bool>() ||
        !torch::isfinite(s->exp_avg_sq()).all().item<bool>())
      throw error("checkpoint '", path, "': the optimiser state is corrupt (wrong shape, NaN or inf)");
  }
  const RunPosition at{static_cast<int>(value("epoch", &c10::IValue::isInt, "integer").toInt()),
                       value("step_in_epoch", &c10::IValue::isInt, "integer").toInt(),
                       value("global_step", &c10::IValue::isInt, "integer").toInt(),
                       value("elapsed_s", &c10::IValue::isDouble, "number").toDouble()};
  if (at.epoch < 0 || at.step_in_epoch < 0 || at.global_step < 0 || !std::isfinite(at.elapsed_s))
    throw error("checkpoint '", path, "' records an impossible position (epoch ", at.epoch, ", step ", at.global_step, ")");
  return at;
}

}  // namespace

RunPosition load_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const std::string& objective,
                            const std::string& path) {
  // Whatever LibTorch throws on a damaged checkpoint ends as a saga::Error naming the file.
  try {
    return load_checkpoint_from(net, opt, objective, path);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw error("checkpoint '", path, "' is damaged: ", what.substr(0, what.find('\n')));
  }
}

std::string checkpoint_log(const std::string& path) {
  model::check_archive_integrity(path, "checkpoint");
  try {
    torch::serialize::InputArchive a;
    a.load_from(path);
    c10::IValue v, n;
    if (a.try_read("log_deflated", v) && a.try_read("log_bytes", n)) {
      if (!v.isString() || !n.isInt() || n.toInt() < 0 || n.toInt() > (int64_t{1} << 32))
        throw error("checkpoint '", path, "': its log is damaged");
      std::string log(static_cast<size_t>(n.toInt()), '\0');
      uLongf size = static_cast<uLongf>(log.size());
      const std::string& packed = v.toStringRef();
      if (uncompress(reinterpret_cast<Bytef*>(log.data()), &size, reinterpret_cast<const Bytef*>(packed.data()),
                     static_cast<uLong>(packed.size())) != Z_OK ||
          size != log.size())
        throw error("checkpoint '", path, "': its log is damaged (it does not unpack)");
      return log;
    }
    if (!a.try_read("log", v)) return "";  // the first park files kept it as text
    if (!v.isString()) throw error("checkpoint '", path, "': its log is not text");
    return v.toStringRef();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw error("checkpoint '", path, "' cannot be read (corrupt?): ", what.substr(0, what.find('\n')));
  }
}

void sum_over_ranks(Averages& a, Collective& col) {
  RankingCounts& r = a.ranking;
  auto t = torch::tensor({a.loss, a.traj, a.score, a.smooth, a.safe, a.goal, a.acc, static_cast<double>(a.n),
                          static_cast<double>(r.samples), static_cast<double>(r.top1), static_cast<double>(r.top3),
                          r.regret_sum, static_cast<double>(r.checked), static_cast<double>(r.safe_available),
                          static_cast<double>(r.safe_choice), static_cast<double>(r.collision_choice),
                          static_cast<double>(r.best_j_unsafe)},
                         torch::kFloat64);
  col.all_reduce_sum(t);
  const auto v = t.accessor<double, 1>();
  const auto count = [&](int i) { return static_cast<std::int64_t>(std::llround(v[i])); };
  a.loss = v[0], a.traj = v[1], a.score = v[2], a.smooth = v[3], a.safe = v[4], a.goal = v[5], a.acc = v[6];
  a.n = count(7);
  r.samples = count(8), r.top1 = count(9), r.top3 = count(10), r.regret_sum = v[11], r.checked = count(12);
  r.safe_available = count(13), r.safe_choice = count(14), r.collision_choice = count(15), r.best_j_unsafe = count(16);
}


std::string weights_digest(const model::PlannerNet& net) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes
  const auto eat = [&h](const torch::Tensor& t) {
    const auto c = t.contiguous();
    const auto* p = static_cast<const unsigned char*>(c.data_ptr());
    for (std::int64_t i = 0, n = c.numel() * static_cast<std::int64_t>(c.element_size()); i < n; ++i)
      h = (h ^ p[i]) * 1099511628211ull;
  };
  for (const auto& p : net->parameters()) eat(p);
  for (const auto& b : net->buffers()) eat(b);
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

void average_buffers_over_ranks(model::PlannerNet& net, Collective& col) {
  torch::NoGradGuard no_grad;
  for (auto& b : net->named_buffers()) {
    if (b.value().scalar_type() != torch::kFloat32) continue;  // num_batches_tracked: the same everywhere
    auto sum = b.value().to(torch::kFloat64);
    col.all_reduce_sum(sum);
    b.value().copy_(sum / col.world_size());
  }
}

}  // namespace saga::train::detail
