#include "saga/train/trainer.hpp"

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

#include "saga/core/allocator.hpp"
#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/model_file.hpp"
#include "saga/train/dataset.hpp"
#include "saga/world/map_io.hpp"

namespace saga::train {

namespace fs = std::filesystem;

TrainConfig read_train_config(const Config& config) {
  TrainConfig c;
  SectionReader(config.section("train"), config.source() + ": train")
      .field("epochs", c.epochs)
      .field("batch_size", c.batch_size)
      .field("learning_rate", c.learning_rate)
      .field("lr_schedule", c.lr_schedule)
      .field("weight_decay", c.weight_decay)
      .field("grad_clip_norm", c.grad_clip_norm)
      .field("val_fraction", c.val_fraction)
      .field("seed", c.seed)
      .field("threads", c.threads)
      .field("checkpoint_every_steps", c.checkpoint_every_steps)
      .field("log_every_steps", c.log_every_steps)
      .field("max_samples", c.max_samples)
      .field("init_from", c.init_from)
      .finish();
  if (c.epochs < 1 || c.batch_size < 1) throw error(config.source(), ": train.epochs and train.batch_size must be >= 1");
  if (!(c.val_fraction > 0.0 && c.val_fraction < 1.0))
    throw error(config.source(), ": train.val_fraction must be in (0, 1), got ", c.val_fraction);
  if (!(c.learning_rate > 0.0)) throw error(config.source(), ": train.learning_rate must be > 0");
  if (c.lr_schedule != "constant" && c.lr_schedule != "cosine")
    throw error(config.source(), ": train.lr_schedule must be constant or cosine, got '", c.lr_schedule, "'");
  return c;
}

double learning_rate_at(const TrainConfig& c, std::int64_t step, std::int64_t steps_total) {
  if (c.lr_schedule == "constant") return c.learning_rate;
  if (c.lr_schedule != "cosine") throw error("train.lr_schedule must be constant or cosine, got '", c.lr_schedule, "'");
  if (steps_total < 1 || step < 0 || step >= steps_total)
    throw error("learning rate of step ", step, " asked for a run of ", steps_total, " steps");
  const double progress = steps_total > 1 ? static_cast<double>(step) / static_cast<double>(steps_total - 1) : 0.0;
  return 0.5 * c.learning_rate * (1.0 + std::cos(kPi * progress));
}

namespace {

struct Batch {
  torch::Tensor depth, obs;
  CostInputs in;
};

Batch make_batch(const Dataset& ds, const std::vector<std::int64_t>& order, std::int64_t first, int count,
                 std::uint64_t aug_seed, const model::ModelConfig& mc, const AugmentConfig& aug) {
  Batch b;
  const int H = ds.height(), W = ds.width();
  b.depth = torch::empty({count, 1, H, W}, torch::kFloat32);
  b.obs = torch::empty({count, 9}, torch::kFloat32);
  b.in.velocity = torch::empty({count, 3}, torch::kFloat32);
  b.in.acceleration = torch::empty({count, 3}, torch::kFloat32);
  b.in.goal = torch::empty({count, 3}, torch::kFloat32);
  b.in.R_wb = torch::empty({count, 3, 3}, torch::kFloat32);
  b.in.position = torch::empty({count, 3}, torch::kFloat32);
  b.in.map_index = torch::empty({count}, torch::kInt64);
  float* depth = b.depth.data_ptr<float>();
  for (int k = 0; k < count; ++k) {
    const std::int64_t idx = order[static_cast<size_t>(first + k)];
    const Sample s = ds.sample(idx);
    model::depth_into_tensor(s.depth.data(), W, H, mc.max_depth_m, depth + static_cast<size_t>(k) * H * W);
    Rng rng(derive_seed(aug_seed, static_cast<std::uint64_t>(idx)));
    const MotionSample m = draw_motion(rng, s.pose, mc.limits, aug);
    const Observation o = normalize_observation(m.velocity_body, m.accel_body, m.goal_body, mc.limits, mc.goal_scale_m);
    const Mat3 R = world_from_body(s.pose);
    for (int j = 0; j < 3; ++j) {
      b.in.velocity[k][j] = m.velocity_body(j);
      b.in.acceleration[k][j] = m.accel_body(j);
      b.in.goal[k][j] = m.goal_body(j);
      b.in.position[k][j] = s.pose.position(j);
      for (int i = 0; i < 3; ++i) b.in.R_wb[k][j][i] = R(j, i);
    }
    for (int j = 0; j < 9; ++j) b.obs[k][j] = o(j);
    b.in.map_index[k] = s.map;
  }
  return b;
}

// Background producer of the batches of one epoch, so that decoding overlaps the network.
class Loader {
 public:
  Loader(std::function<Batch(std::int64_t)> make, std::int64_t first, std::int64_t last)
      : make_(std::move(make)), thread_([this, first, last] { run(first, last); }) {}
  ~Loader() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Batch next() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return !queue_.empty() || !error_.empty(); });
    if (!error_.empty()) throw Error(error_);
    Batch b = std::move(queue_.front());
    queue_.pop_front();
    cv_.notify_all();
    return b;
  }

 private:
  void run(std::int64_t first, std::int64_t last) {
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
  std::function<Batch(std::int64_t)> make_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Batch> queue_;
  std::string error_;
  bool stop_ = false;
  std::thread thread_;
};

struct Averages {
  double loss = 0, traj = 0, score = 0, smooth = 0, safe = 0, goal = 0, acc = 0;
  std::int64_t n = 0;
  RankingCounts ranking;
  void add(const LossTerms& l, const torch::Tensor& predicted, int count) {
    ranking += ranking_counts(predicted, l.cost);
    loss += l.loss.item<double>() * count;
    traj += l.traj.item<double>() * count;
    score += l.score.item<double>() * count;
    smooth += l.smoothness.item<double>() * count;
    safe += l.safety.item<double>() * count;
    goal += l.goal.item<double>() * count;
    acc += l.acceleration.item<double>() * count;
    n += count;
  }
  std::string csv() const {
    std::ostringstream os;
    os.precision(8);
    const double k = n > 0 ? 1.0 / n : 0.0;
    os << n << "," << loss * k << "," << traj * k << "," << score * k << "," << smooth * k << "," << safe * k << ","
       << goal * k << "," << acc * k << "," << ranking.top1_rate() << "," << ranking.top3_rate() << ","
       << ranking.mean_regret();
    return os.str();
  }
  double mean_loss() const { return n > 0 ? loss / n : 0.0; }
};

// top1, top3, regret: the offline measure of the score head (RankingCounts) over the rows' samples.
const char* kCsvHeader =
    "epoch,step,split,samples,loss,traj,score,smoothness,safety,goal,acceleration,top1,top3,regret,samples_per_s,"
    "elapsed_s";

// The samples a run uses: the first max_samples of the dataset (all when 0).
std::int64_t usable_samples(const Dataset& ds, const TrainConfig& tc) {
  return tc.max_samples > 0 ? std::min(tc.max_samples, ds.size()) : ds.size();
}

// LibTorch's intra-op threads for train.threads (0 = all cores); returns the count.
int use_threads(const TrainConfig& tc) {
  const int threads = tc.threads > 0 ? tc.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(threads);
  return threads;
}

// The samples train() holds out for validation: the first val_fraction of a seeded permutation.
struct Split {
  std::vector<std::int64_t> val, train;
};
Split split_samples(std::int64_t N, const TrainConfig& tc) {
  std::vector<std::int64_t> perm(static_cast<size_t>(N));
  std::iota(perm.begin(), perm.end(), 0);
  Rng rng(derive_seed(tc.seed, 7));
  for (std::int64_t i = N - 1; i > 0; --i) std::swap(perm[i], perm[rng.below(static_cast<std::uint64_t>(i + 1))]);
  const std::int64_t n_val = std::max<std::int64_t>(1, std::llround(N * tc.val_fraction));
  return {std::vector<std::int64_t>(perm.begin(), perm.begin() + n_val),
          std::vector<std::int64_t>(perm.begin() + n_val, perm.end())};
}

// The validation losses and the ranking measure of `net` over `samples` (eval mode, no gradient;
// the augmentation seeded apart from training's, the same for every epoch and model).
Averages evaluate_on(model::PlannerNet& net, const Dataset& ds, const std::vector<std::int64_t>& samples,
                     const EsdfBank& bank, const model::ModelConfig& mc, const TrainConfig& tc, const CostWeights& w,
                     const AugmentConfig& aug) {
  torch::NoGradGuard no_grad;
  const bool training = net->is_training();
  net->eval();
  Averages a;
  const std::int64_t n = static_cast<std::int64_t>(samples.size());
  for (std::int64_t s = 0; s < n; s += tc.batch_size) {
    const int count = static_cast<int>(std::min<std::int64_t>(tc.batch_size, n - s));
    const Batch b = make_batch(ds, samples, s, count, derive_seed(tc.seed, 999), mc, aug);
    const model::NetOutput out = net->forward(b.depth, b.obs);
    a.add(planner_loss(out.u, out.score, b.in, bank, mc.lattice, mc.limits, w), out.score, count);
  }
  net->train(training);
  return a;
}

template <class T>
void put(YAML::Emitter& e, const char* key, const T& value) {
  e << YAML::Key << key << YAML::Value << value;
}

// What the weights are trained for besides the network: the cost, the state augmentation and the
// optimisation settings that change the result (not threads or log cadence, nor the epoch count
// unless the learning-rate schedule depends on it). The manifest records it; a checkpoint
// carries it, so a resume cannot switch objective half way.
std::string objective_yaml(const CostWeights& w, const AugmentConfig& g, const TrainConfig& t) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap << YAML::Key << "cost" << YAML::Value << YAML::BeginMap;
  put(e, "smoothness", w.smoothness);
  put(e, "acceleration", w.acceleration);
  put(e, "safety", w.safety);
  put(e, "goal", w.goal);
  put(e, "goal_lateral", w.goal_lateral);
  put(e, "safety_d0_m", w.safety_d0_m);
  put(e, "safety_sigma_m", w.safety_sigma_m);
  put(e, "ceiling_m", w.ceiling_m);
  put(e, "safety_samples", w.safety_samples);
  if (w.barrier > 0.0) {  // only when on: the objective of every earlier checkpoint stays the same text
    put(e, "barrier", w.barrier);
    put(e, "barrier_m", w.barrier_m);
  }
  put(e, "traj", w.traj);
  put(e, "score", w.score);
  if (w.score_ranking > 0.0) {  // only when on, as the barrier
    put(e, "score_ranking", w.score_ranking);
    put(e, "ranking_temperature", w.ranking_temperature);
  }
  e << YAML::EndMap << YAML::Key << "augment" << YAML::Value << YAML::BeginMap;
  put(e, "vx_offset", g.vx_offset);
  put(e, "vx_lognormal_mu", g.vx_lognormal_mu);
  put(e, "vx_lognormal_sigma", g.vx_lognormal_sigma);
  put(e, "vy_sigma", g.vy_sigma);
  put(e, "vz_sigma", g.vz_sigma);
  put(e, "a_sigma_xy", g.a_sigma_xy);
  put(e, "a_sigma_z", g.a_sigma_z);
  put(e, "limit", g.limit);
  put(e, "goal_length_m", g.goal_length_m);
  put(e, "goal_yaw_sigma_deg", g.goal_yaw_sigma_deg);
  put(e, "goal_pitch_sigma_deg", g.goal_pitch_sigma_deg);
  put(e, "goal_pull_probability", g.goal_pull_probability);
  put(e, "goal_pull_min_m", g.goal_pull_min_m);
  e << YAML::EndMap << YAML::Key << "train" << YAML::Value << YAML::BeginMap;
  put(e, "batch_size", t.batch_size);
  put(e, "learning_rate", t.learning_rate);
  if (t.lr_schedule != "constant") {  // absent for constant, so older checkpoints still resume
    put(e, "lr_schedule", t.lr_schedule);
    put(e, "lr_schedule_epochs", t.epochs);
  }
  put(e, "weight_decay", t.weight_decay);
  put(e, "grad_clip_norm", t.grad_clip_norm);
  put(e, "val_fraction", t.val_fraction);
  put(e, "seed", t.seed);
  put(e, "max_samples", t.max_samples);
  if (!t.init_from.empty()) put(e, "init_from", t.init_from);  // only when set, as the barrier
  e << YAML::EndMap << YAML::EndMap;
  return e.c_str();
}

// The weights of model file `path` into `net`, whose architecture it must have (all but the
// initialisation seed, which the copied weights make moot).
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

void save_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, int epoch, std::int64_t step_in_epoch,
                     std::int64_t global_step, double elapsed, const std::string& objective, const std::string& path) {
  torch::serialize::OutputArchive a;
  torch::serialize::OutputArchive w, o;
  net->save(w);
  opt.save(o);
  a.write("net", w);
  a.write("optimizer", o);
  a.write("epoch", c10::IValue(static_cast<int64_t>(epoch)));
  a.write("step_in_epoch", c10::IValue(static_cast<int64_t>(step_in_epoch)));
  a.write("global_step", c10::IValue(static_cast<int64_t>(global_step)));
  a.write("elapsed_s", c10::IValue(elapsed));
  a.write("config", c10::IValue(net->config().to_yaml()));
  a.write("objective", c10::IValue(objective));
  const std::string tmp = path + ".tmp";
  a.save_to(tmp);
  fs::rename(tmp, path);
}

}  // namespace

TrainSummary train(const model::ModelConfig& mc_in, const TrainConfig& tc, const CostWeights& weights,
                   const AugmentConfig& aug, const std::string& data_dir, const std::string& run_dir, bool resume,
                   const std::string& command_line, const std::function<void(const TrainProgress&)>& progress) {
  keep_freed_memory();  // saga/core/allocator.hpp: no page faults for each step's buffers
  const Dataset ds = Dataset::open(data_dir);
  model::ModelConfig mc = mc_in;
  if (ds.width() != mc.input_width || ds.height() != mc.input_height)
    throw error("dataset '", data_dir, "' holds ", ds.width(), "x", ds.height(), " depth images, the model expects ",
                mc.input_width, "x", mc.input_height);
  mc.max_depth_m = ds.max_range_m();
  const std::int64_t N = usable_samples(ds, tc);
  const Split split = split_samples(N, tc);
  const std::vector<std::int64_t>& val = split.val;
  const std::vector<std::int64_t>& train_set = split.train;
  const std::int64_t steps_per_epoch = static_cast<std::int64_t>(train_set.size()) / tc.batch_size;
  if (steps_per_epoch < 1)
    throw error("dataset '", data_dir, "' has ", train_set.size(), " training samples, fewer than one batch of ",
                tc.batch_size);
  const int threads = use_threads(tc);

  fs::create_directories(run_dir);
  const std::string objective = objective_yaml(weights, aug, tc);
  const std::string ckpt = run_dir + "/checkpoint.pt", log_path = run_dir + "/log.csv";
  const EsdfBank bank(ds.esdfs());
  mc.seed = tc.seed;
  model::PlannerNet net = model::make_network(mc);
  torch::optim::AdamW opt(net->parameters(),
                          torch::optim::AdamWOptions(tc.learning_rate).weight_decay(tc.weight_decay));
  int start_epoch = 0;
  std::int64_t start_step = 0, global_step = 0;
  double elapsed_before = 0.0;
  if (resume && fs::exists(ckpt)) {
    torch::serialize::InputArchive a;
    try {
      a.load_from(ckpt);
    } catch (const c10::Error& e) {
      throw error("checkpoint '", ckpt, "' cannot be read: ", e.what_without_backtrace());
    }
    c10::IValue cfg, ep, st, gs, el;
    a.read("config", cfg);
    if (cfg.toStringRef() != net->config().to_yaml())
      throw error("checkpoint '", ckpt, "' was made with another model configuration; use a new --out folder");
    c10::IValue obj;
    if (a.try_read("objective", obj) && obj.toStringRef() != objective)
      throw error("checkpoint '", ckpt, "' was trained with other cost, augment or train settings:\n",
                  obj.toStringRef(), "\nthis run asks for\n", objective,
                  "\npass the settings it was started with (see its manifest), or use a new --out folder");
    torch::serialize::InputArchive w, o;
    a.read("net", w);
    a.read("optimizer", o);
    net->load(w);
    opt.load(o);
    a.read("epoch", ep);
    a.read("step_in_epoch", st);
    a.read("global_step", gs);
    a.read("elapsed_s", el);
    start_epoch = static_cast<int>(ep.toInt());
    start_step = st.toInt();
    global_step = gs.toInt();
    elapsed_before = el.toDouble();
    // Keep the log rows up to the checkpoint: what came after it is trained again.
    std::ifstream in(log_path);
    std::ostringstream kept;
    kept << kCsvHeader << "\n";
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::string e, s;
      std::getline(ls, e, ',');
      std::getline(ls, s, ',');
      if (!s.empty() && std::stoll(s) <= global_step) kept << line << "\n";
    }
    write_file_atomically(log_path, kept.str());
  } else {
    if (fs::exists(ckpt) && !resume)
      throw error("run folder '", run_dir, "' already holds a checkpoint: pass --resume to continue it, or use a new --out");
    if (!tc.init_from.empty()) init_weights(net, tc.init_from);
    write_file_atomically(log_path, std::string(kCsvHeader) + "\n");
  }
  std::ofstream log(log_path, std::ios::app);

  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const std::int64_t steps_total = steps_per_epoch * tc.epochs;
  const std::int64_t first_global = global_step;
  TrainSummary summary;
  Averages last_val, window;

  auto evaluate = [&]() { return evaluate_on(net, ds, val, bank, mc, tc, weights, aug); };

  for (int epoch = start_epoch; epoch < tc.epochs; ++epoch) {
    std::vector<std::int64_t> order = train_set;
    Rng rng(derive_seed(tc.seed, 100 + static_cast<std::uint64_t>(epoch)));
    for (std::int64_t i = static_cast<std::int64_t>(order.size()) - 1; i > 0; --i)
      std::swap(order[i], order[rng.below(static_cast<std::uint64_t>(i + 1))]);
    const std::uint64_t aug_seed = derive_seed(tc.seed, 10000 + static_cast<std::uint64_t>(epoch));
    const std::int64_t first = epoch == start_epoch ? start_step : 0;
    Loader loader([&](std::int64_t s) { return make_batch(ds, order, s * tc.batch_size, tc.batch_size, aug_seed, mc, aug); },
                  first, steps_per_epoch);
    net->train();
    for (std::int64_t s = first; s < steps_per_epoch; ++s) {
      const Batch b = loader.next();
      const model::NetOutput out = net->forward(b.depth, b.obs);
      const LossTerms l = planner_loss(out.u, out.score, b.in, bank, mc.lattice, mc.limits, weights);
      if (!std::isfinite(l.loss.item<double>()))
        throw error("training diverged at step ", global_step, " (loss is not finite); lower train.learning_rate");
      const double lr = learning_rate_at(tc, global_step, steps_total);
      for (auto& group : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
      opt.zero_grad();
      l.loss.backward();
      if (tc.grad_clip_norm > 0) torch::nn::utils::clip_grad_norm_(net->parameters(), tc.grad_clip_norm);
      opt.step();
      ++global_step;
      window.add(l, out.score, tc.batch_size);
      const double el = seconds();
      const double rate = (global_step - first_global) * tc.batch_size / std::max(el, 1e-9);
      if (global_step % tc.log_every_steps == 0 || s + 1 == steps_per_epoch) {
        log << epoch << "," << global_step << ",train," << window.csv() << "," << rate << "," << el + elapsed_before
            << "\n";
        log.flush();
        summary.final_train_loss = window.mean_loss();
        window = Averages();
      }
      if (progress) {
        progress({epoch + 1, tc.epochs, global_step, steps_total, rate,
                  (steps_total - global_step) * tc.batch_size / std::max(rate, 1e-9), l.loss.item<double>()});
      }
      if (tc.checkpoint_every_steps > 0 && global_step % tc.checkpoint_every_steps == 0)
        save_checkpoint(net, opt, epoch, s + 1, global_step, el + elapsed_before, objective, ckpt);
    }
    last_val = evaluate();
    log << epoch << "," << global_step << ",val," << last_val.csv() << ",0," << seconds() + elapsed_before << "\n";
    log.flush();
    save_checkpoint(net, opt, epoch + 1, 0, global_step, seconds() + elapsed_before, objective, ckpt);
  }
  if (last_val.n == 0) last_val = evaluate();

  summary.steps = global_step;
  summary.seconds = seconds();
  summary.samples_per_s = (global_step - first_global) * tc.batch_size / std::max(summary.seconds, 1e-9);
  const double k = 1.0 / std::max<std::int64_t>(1, last_val.n);
  summary.final_val_loss = last_val.loss * k;
  summary.final_val_safety = last_val.safe * k;
  summary.final_val_goal = last_val.goal * k;
  summary.final_val_smoothness = last_val.smooth * k;
  summary.final_val_acc = last_val.acc * k;
  summary.final_val_score = last_val.score * k;
  summary.final_val_ranking = last_val.ranking;

  YAML::Emitter meta;
  meta << YAML::BeginMap;
  meta << YAML::Key << "command" << YAML::Value << command_line;
  meta << YAML::Key << "dataset" << YAML::Value << data_dir;
  meta << YAML::Key << "dataset_samples" << YAML::Value << N;
  meta << YAML::Key << "dataset_map_seeds" << YAML::Value << YAML::Flow << ds.map_seeds();
  meta << YAML::Key << "seed" << YAML::Value << tc.seed;
  meta << YAML::Key << "epochs" << YAML::Value << tc.epochs;
  meta << YAML::Key << "batch_size" << YAML::Value << tc.batch_size;
  meta << YAML::Key << "learning_rate" << YAML::Value << tc.learning_rate;
  meta << YAML::Key << "lr_schedule" << YAML::Value << tc.lr_schedule;
  meta << YAML::Key << "steps" << YAML::Value << global_step;
  meta << YAML::Key << "training_seconds" << YAML::Value << summary.seconds + elapsed_before;
  meta << YAML::Key << "threads" << YAML::Value << threads;
  meta << YAML::Key << "final_train_loss" << YAML::Value << summary.final_train_loss;
  meta << YAML::Key << "final_val" << YAML::Value << YAML::BeginMap;
  meta << YAML::Key << "loss" << YAML::Value << summary.final_val_loss;
  meta << YAML::Key << "score" << YAML::Value << summary.final_val_score;
  meta << YAML::Key << "smoothness" << YAML::Value << summary.final_val_smoothness;
  meta << YAML::Key << "safety" << YAML::Value << summary.final_val_safety;
  meta << YAML::Key << "goal" << YAML::Value << summary.final_val_goal;
  meta << YAML::Key << "acceleration" << YAML::Value << summary.final_val_acc;
  meta << YAML::Key << "top1" << YAML::Value << last_val.ranking.top1_rate();
  meta << YAML::Key << "top3" << YAML::Value << last_val.ranking.top3_rate();
  meta << YAML::Key << "regret" << YAML::Value << last_val.ranking.mean_regret();
  meta << YAML::EndMap;
  meta << YAML::Key << "objective" << YAML::Value << YAML::Load(objective);
  meta << YAML::EndMap;
  const std::string meta_yaml = std::string(meta.c_str()) + "\n";
  summary.model_path = run_dir + "/model.pt";
  net->eval();
  model::save_model(net, summary.model_path, meta_yaml);
  write_file_atomically(run_dir + "/manifest.yaml", net->config().to_yaml() + "\n" + meta_yaml);
  return summary;
}

ScoreReport score_model(const std::string& model_path, const std::string& data_dir, const TrainConfig& tc,
                        const CostWeights& weights, const AugmentConfig& aug, bool all_samples) {
  const Dataset ds = Dataset::open(data_dir);
  model::LoadedModel loaded = model::load_model(model_path);
  model::PlannerNet& net = loaded.net;
  const model::ModelConfig& mc = net->config();
  if (ds.width() != mc.input_width || ds.height() != mc.input_height)
    throw error("dataset '", data_dir, "' holds ", ds.width(), "x", ds.height(), " depth images, model '", model_path,
                "' expects ", mc.input_width, "x", mc.input_height);
  const std::int64_t N = usable_samples(ds, tc);
  std::vector<std::int64_t> samples;
  if (all_samples) {
    samples.resize(static_cast<size_t>(N));
    std::iota(samples.begin(), samples.end(), 0);
  } else {
    samples = split_samples(N, tc).val;
  }
  use_threads(tc);
  const EsdfBank bank(ds.esdfs());
  const Averages a = evaluate_on(net, ds, samples, bank, mc, tc, weights, aug);
  ScoreReport r;
  const double k = 1.0 / std::max<std::int64_t>(1, a.n);
  r.samples = a.n;
  r.loss = a.loss * k;
  r.score_loss = a.score * k;
  r.mean_cost = a.traj * k;
  r.ranking = a.ranking;
  return r;
}

}  // namespace saga::train
