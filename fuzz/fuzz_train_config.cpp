// The training configuration: a configuration file plus one --set, as fuzz_config
// takes them (the first line the assignment, the rest the YAML file), read by every section
// reader `saga train` uses: bank, dataset, augment, train, closed_loop and its flights, cost,
// model. Where the bank section reads, the map bank is laid out (its maps' plans, the seeds kept
// apart between training and validation, the epochs' map orders and step groups) without making
// a map: that is what `saga train` checks before it writes anything.
#include <algorithm>
#include <cstdint>

#include "fuzz_support.hpp"
#include "saga/core/config.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "saga/model/model_config.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/closed_loop_flights.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/trainer.hpp"
#include "saga/world/camera.hpp"

namespace {

void lay_out_bank(const saga::Config& config) {
  const saga::train::BankConfig bank = saga::train::read_bank_config(config);
  const saga::train::TrainConfig train = saga::train::read_train_config(config);
  // A bank of a million maps is valid; its layout alone takes longer than a fuzz input may.
  if (static_cast<std::int64_t>(bank.train_maps) + bank.val_maps > 20000) return;
  const saga::train::MapBank layout(bank, saga::train::bank_geometry(config), saga::world::read_camera(config),
                                    train.seed);
  const std::int64_t steps = std::max<std::int64_t>(1, bank.samples_per_epoch / std::max(1, train.batch_size));
  for (const int epoch : {0, 1, 7}) {
    (void)layout.epoch_maps(epoch);
    for (int g = 0; g < std::min(layout.groups_per_epoch(), 64); ++g) {
      const std::int64_t first = layout.first_step_of_group(g, steps);
      if (first < steps) (void)layout.group_of_step(first, steps);
    }
    (void)layout.sample_seed(epoch, steps - 1, std::max(0, train.batch_size - 1));
  }
  (void)layout.train_dir();
  (void)layout.val_dir();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return saga::fuzz::expect_only_saga_errors([&] {
    const saga::Config config = saga::fuzz::config_from_input(data, size);
    const auto readers = {
        +[](const saga::Config& c) { saga::train::read_bank_config(c); },
        +[](const saga::Config& c) { saga::train::read_dataset_config(c); },
        +[](const saga::Config& c) { saga::train::read_augment_config(c); },
        +[](const saga::Config& c) { saga::train::read_train_config(c); },
        +[](const saga::Config& c) { saga::train::read_closed_loop_config(c); },
        +[](const saga::Config& c) { saga::train::read_closed_loop_flights(c); },
        +[](const saga::Config& c) { saga::read_cost_weights(c); },
        +[](const saga::Config& c) { saga::model::read_model_config(c); },
        +[](const saga::Config& c) { lay_out_bank(c); },
    };
    for (const auto& read : readers) saga::fuzz::expect_only_saga_errors([&] { read(config); });
  });
}
