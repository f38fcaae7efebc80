// Model files (a LibTorch archive of weights and the architecture's YAML).
#include "fuzz_support.hpp"
#include "saga/model/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = saga::fuzz::write_scratch(data, size, ".pt");
  return saga::fuzz::expect_only_saga_errors([&] { (void)saga::model::load_model(path); });
}
