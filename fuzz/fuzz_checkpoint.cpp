// Training checkpoints: weights, optimiser state and the run's position, for --resume. The seed
// (a real checkpoint of the default network, ~7 MB) is made at start-up into
// $SAGA_FUZZ_SEED_DIR when that is set, rather than kept in the repository.
#include <torch/torch.h>

#include <filesystem>

#include "../src/train/checkpoint.hpp"
#include "fuzz_support.hpp"
#include "saga/model/networks.hpp"

namespace {

saga::model::PlannerNet& net() {
  static saga::model::PlannerNet n = saga::model::make_network(saga::model::ModelConfig{});
  return n;
}

torch::optim::AdamW& optimiser() {
  static torch::optim::AdamW opt(net()->parameters(), torch::optim::AdamWOptions(1e-3));
  return opt;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("SAGA_FUZZ_SEED_DIR");
  if (!dir || !*dir) return 0;
  const std::string seed = std::string(dir) + "/checkpoint.pt";
  if (std::filesystem::exists(seed)) return 0;
  std::filesystem::create_directories(dir);
  saga::train::detail::save_checkpoint(net(), optimiser(), saga::train::detail::RunPosition{1, 2, 30, 4.5}, "fuzz", seed);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = saga::fuzz::write_scratch(data, size, ".pt");
  return saga::fuzz::expect_only_saga_errors(
      [&] { (void)saga::train::detail::load_checkpoint(net(), optimiser(), "fuzz", path); });
}
