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

}  // namespace saga::fuzz
