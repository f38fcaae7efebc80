#pragma once
// The configuration sections training owns, each read by its reader, so that a bad key or value
// is refused when a configuration loads.
#include "saga/core/config.hpp"

namespace saga::train {

// augment, dataset, bank, train and closed_loop.
void check_training_sections(const Config& config);

}  // namespace saga::train
