// The `train` section and the learning-rate schedule (saga/train/trainer.hpp).
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/types.hpp"
#include "saga/train/trainer.hpp"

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
      .field("keep_epoch_models", c.keep_epoch_models)
      .finish();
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

}  // namespace saga::train
