#include "saga/train/sections.hpp"

#include "saga/train/augment.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/trainer.hpp"

namespace saga::train {

void check_training_sections(const Config& c) {
  read_augment_config(c);
  read_dataset_config(c);
  read_bank_config(c);
  read_train_config(c);
  read_closed_loop_config(c);
}

}  // namespace saga::train
