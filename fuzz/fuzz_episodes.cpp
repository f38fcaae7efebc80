// The episode records that `saga eval merge` joins: one JSON line each.
#include <sstream>

#include "fuzz_support.hpp"
#include "saga/bench/evaluation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<saga::bench::EpisodeRecord> records;
  for (std::string line; std::getline(in, line);)
    saga::fuzz::expect_only_saga_errors([&] { records.push_back(saga::bench::from_json_line(line)); });
  return saga::fuzz::expect_only_saga_errors([&] {
    (void)saga::bench::results_table_markdown(records);
    (void)saga::bench::results_csv(records);
  });
}
