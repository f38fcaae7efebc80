#pragma once
// What every fuzz target shares: the input written to a file of its own (the loaders under test
// read paths, as the command line does), and the rule that a loader may only return or throw
// saga::Error. Anything else (another exception, a sanitizer report, a signal) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "saga/core/config.hpp"
#include "saga/core/error.hpp"

namespace saga::fuzz {

// A per-process scratch file with `suffix` (the loaders choose by extension).
inline std::string scratch_path(const char* suffix) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/saga-fuzz-" + std::to_string(::getpid()) + suffix;
}

inline std::string write_scratch(const uint8_t* data, size_t size, const char* suffix) {
  const std::string path = scratch_path(suffix);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return path;
}

// Runs `body`; saga::Error is the loader refusing the input by name, which is correct. Any other
// exception aborts, so that libFuzzer records the input.
template <typename F>
int expect_only_saga_errors(F&& body) {
  try {
    body();
  } catch (const saga::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: an exception other than saga::Error escaped: %s\n", e.what());
    std::abort();
  }
  return 0;
}

// The configuration of an input as fuzz_config and fuzz_train_config take it: the first line a
// --set assignment (may be empty), the rest the YAML file. Throws saga::Error as the CLI would.
inline Config config_from_input(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t eol = input.find('\n');
  const std::string assignment = input.substr(0, eol);
  Config config = Config::from_string(eol == std::string::npos ? "" : input.substr(eol + 1), "fuzz.yaml");
  if (!assignment.empty()) config.set(assignment);
  return config;
}

}  // namespace saga::fuzz
