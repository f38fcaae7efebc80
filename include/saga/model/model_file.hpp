#pragma once
// Model files: the weights plus the architecture config (and free-form metadata) in one
// LibTorch archive, so `--model FILE` alone rebuilds the network. Written atomically.
#include <string>

#include "saga/model/networks.hpp"

namespace saga::model {

constexpr int kModelFormatVersion = 1;

struct LoadedModel {
  PlannerNet net{nullptr};
  std::string metadata_yaml;  // training provenance, when the file has it
};

void save_model(PlannerNet& net, const std::string& path, const std::string& metadata_yaml = "");
// Throws saga::Error naming the file when it is missing, truncated, foreign or of another
// format version; `make_hint` is appended to the missing-file message (the command that makes one).
LoadedModel load_model(const std::string& path, const std::string& make_hint = "");

// Checks the ZIP container of a LibTorch archive before LibTorch parses it: the end record, every
// central-directory entry and local header inside the file, and the CRC-32 of every stored entry.
// LibTorch 1.13 does not verify the CRCs, and its TorchScript parser can crash (SIGSEGV) on a
// corrupted code entry (found by fuzz_model_file); a damaged file is refused here by name instead.
// Throws saga::Error naming `what`.
void check_archive_integrity(const std::string& path, const std::string& what);

// Loads `archive` into `net` and checks what LibTorch does not: every parameter and buffer keeps
// the shape the architecture gives it (InputArchive would silently take another) and holds
// finite values. Throws saga::Error naming `what` and the first bad tensor.
void load_weights_checked(PlannerNet& net, torch::serialize::InputArchive& archive, const std::string& what);

}  // namespace saga::model
