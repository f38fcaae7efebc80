#pragma once
// Choosing the epoch of a training run to ship on validation data only (`saga select`,
// docs/training.md "Choosing the epoch to ship"): the run's kept epoch models (`epoch-NNN.pt`,
// train.keep_epoch_models), their validation rows in `log.csv`, and the rule that ranks them by
// the held-out collision choice or by flights on validation maps.
#include <map>
#include <string>
#include <vector>

namespace saga::train {

// One epoch's validation row of log.csv, as saga train wrote it: its last one (a resumed run may
// repeat a row), its loss, and its collision choice (NaN when the row has none: a validation
// split without clearances).
struct ValidationRow {
  double loss = 0.0;
  double collision_choice = 0.0;
};

// The last validation row of each epoch (0-based, as log.csv counts them) of a saga train log.csv.
// A last line without its newline is a row still being written and is left out (`partial` says
// so when given). Throws saga::Error naming the file and line for a file that is not such a log
// (no header, missing columns, a field count that is not the header's, a number that is not one).
std::map<int, ValidationRow> read_validation_rows(const std::string& log_csv_path, bool* partial = nullptr);

struct EpochCandidate {
  int epoch = 0;       // 1-based, as the model file's name: epoch-001.pt follows log.csv's epoch 0
  std::string name;    // "epoch-NNN": the model file RUN/epoch-NNN.pt
  double val_loss = 0.0, val_collision = 0.0;
  int flights = 0, successes = 0, collisions = 0, timeouts = 0;  // --by flights
};

// The run folder's epoch models (regular files named exactly epoch-NNN.pt, NNN the epoch printed
// with at least three digits), in epoch order.
std::vector<EpochCandidate> kept_epochs(const std::string& run_dir);

enum class SelectBy { kHeldOut, kFlights };

// The rule: held-out, the lowest collision choice, ties to the lower validation loss; flights, the
// most successes, ties to the held-out rule; what is left, the later epoch. Index into
// `candidates` (not empty).
size_t choose_epoch(const std::vector<EpochCandidate>& candidates, SelectBy by);

// Spearman's rank correlation of a and b (ties share their mean rank); NaN when either is constant
// or has fewer than two values.
double spearman(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace saga::train
