// The `train` section and the learning-rate schedule (saga/train/trainer.hpp), and the text of a
// run's objective that its checkpoints must match.
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/types.hpp"
#include "saga/train/precision.hpp"
#include "saga/train/trainer.hpp"
#include "checkpoint.hpp"

namespace saga::train {

TrainConfig read_train_config(const Config& config) {
  TrainConfig c;
  // Ranges checked here, where the keys are read: a zero logging interval divided by zero, a
  // negative epoch count trained nothing.
  SectionReader(config.section("train"), config.source() + ": train")
      .field("epochs", c.epochs, 1, 100000)
      .field("batch_size", c.batch_size, 1, 65536)
      .field("learning_rate", c.learning_rate, 1e-12, 10.0)
      .field("lr_schedule", c.lr_schedule)
      .field("weight_decay", c.weight_decay, 0.0, 10.0)
      .field("grad_clip_norm", c.grad_clip_norm, 0.0, 1e9)
      .field("val_fraction", c.val_fraction)
      .field("seed", c.seed)
      .field("threads", c.threads, 0, 1024)
      .field("checkpoint_every_steps", c.checkpoint_every_steps, 1, 1000000000)
      .field("log_every_steps", c.log_every_steps, 1, 1000000000)
      .field("max_samples", c.max_samples, std::int64_t{0}, std::int64_t{1} << 40)
      .field("init_from", c.init_from)
      .field("fused", c.fused)
      .field("fused_norm", c.fused_norm)
      .field("blocked_layout", c.blocked_layout)
      .field("keep_epoch_models", c.keep_epoch_models)
      .field("sync_batch_norm", c.sync_batch_norm)
      .field("precision", c.precision)
      .field("depth_store", c.depth_store)
      .finish();
  parse_precision(c.precision);  // fp32 or bf16; whether this CPU has bf16 is the run's check
  if (c.blocked_layout && parse_precision(c.precision) != Precision::kFp32)
    throw error(config.source(), ": train.blocked_layout runs in float32 only (LibTorch's blocked tensors take no "
                "bfloat16 weights in training), but train.precision is ", c.precision,
                ": set train.blocked_layout: false or train.precision: fp32");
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

namespace detail {

namespace {
template <class T>
void put(YAML::Emitter& e, const char* key, const T& value) {
  e << YAML::Key << key << YAML::Value << value;
}
}  // namespace

std::string objective_yaml(const CostWeights& w, const AugmentConfig& g, const TrainConfig& t, const std::string& data,
                           const ClosedLoopConfig& loop) {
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
  if (w.score_objective != "regression") {  // only when not the paper's, as the barrier
    put(e, "score_objective", w.score_objective);
    put(e, "score_collision_m", w.score_collision_m);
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
  if (g.stereo_share > 0.0) {  // only when on, as the barrier
    put(e, "stereo_share", g.stereo_share);
    put(e, "stereo_subpixel_px", g.stereo.subpixel_px);
    put(e, "stereo_hole_probability", g.stereo.hole_probability);
  }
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
  if (t.precision != "fp32") put(e, "precision", t.precision);  // only when not fp32, as the barrier
  e << YAML::EndMap;
  if (!data.empty()) e << YAML::Key << "data" << YAML::Value << YAML::Load(data);  // the map bank's
  if (loop.enabled()) {  // only when on, as the barrier
    e << YAML::Key << "closed_loop" << YAML::Value << YAML::BeginMap;
    put(e, "share", loop.share);
    put(e, "first_epoch", loop.first_epoch);
    put(e, "every_epochs", loop.every_epochs);
    put(e, "maps", loop.maps);
    e << YAML::Key << "speeds" << YAML::Value << YAML::Flow << loop.speeds;
    put(e, "keep_every", loop.keep_every);
    put(e, "rounds_kept", loop.rounds_kept);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  return e.c_str();
}

}  // namespace detail

}  // namespace saga::train
