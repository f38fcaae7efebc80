#pragma once
// Every base planner a flight can name (saga eval --planners, saga demo, Python's Planner, the
// vehicle node's ~planner), in one place: its name, what it is, which selections compose with it
// and how it is made. Each planner family adds its entries (register_*_planners, one file each
// in src/plan/stack/), and builtin_planners() holds those this build has; make_flight_planner
// (saga/plan/stack/flight_planner.hpp) looks a name's base up here and wraps it.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "saga/plan/planner.hpp"
#include "saga/plan/planner_spec.hpp"
#include "saga/plan/stack/flight_stack.hpp"

namespace saga::plan {

struct PlannerEntry {
  // The base name; ending in ':' a prefix (onnx: takes onnx:FILE); empty: every other name, a
  // model name (models_dir/NAME.pt) or a model file.
  std::string name;
  std::string summary;  // one line: what it is (saga eval --help, errors)
  bool oracle = false;  // +oracle composes: its candidates ranked by the training cost on the true map
  bool guide = false;   // +guide composes: a lattice planner steered along a route over its own map
  std::string no_oracle, no_guide;  // why not, where it does not compose (the error's reason)
  // The base planner of `spec` at `speed_mps` (0 = the training speed), +oracle included.
  std::function<std::unique_ptr<Planner>(const PlannerSpec& spec, const FlightStackConfig& config, double speed_mps)>
      make;
};

class PlannerRegistry {
 public:
  PlannerRegistry() = default;
  PlannerRegistry(const PlannerRegistry&) = delete;  // the models' entry refers to the registry it is in
  PlannerRegistry& operator=(const PlannerRegistry&) = delete;
  void add(PlannerEntry entry);  // throws saga::Error for a name added twice
  // The entry of spec.base: its own name, a prefix it starts with, else the models' entry.
  const PlannerEntry& entry(const PlannerSpec& spec) const;
  // Throws saga::Error naming the planner when a selection does not compose with its base.
  void check(const PlannerSpec& spec) const;
  // check, then the entry's make.
  std::unique_ptr<Planner> make(const PlannerSpec& spec, const FlightStackConfig& config, double speed_mps) const;
  const std::vector<PlannerEntry>& entries() const { return entries_; }
  // The known base names: the named entries ("onnx:FILE" for a prefix) and the models of
  // `models_dir` (its NAME.pt files), sorted; and one line of them for messages.
  std::vector<std::string> known_names(const std::string& models_dir) const;
  std::string known_names_line(const std::string& models_dir) const;
  // Throws saga::Error when spec.base is a model name with no models_dir/NAME.pt: the name is not
  // known, with the nearest known name and all of them.
  void refuse_unknown_model(const PlannerSpec& spec, const std::string& models_dir) const;

 private:
  std::vector<PlannerEntry> entries_;
};

// The registry of this build: the privileged expert, the classical planners, ONNX files and
// (with LibTorch) the networks' model files.
const PlannerRegistry& builtin_planners();

// Each family's entries (src/plan/stack/register_*.cpp).
void register_privileged_planners(PlannerRegistry& registry);  // expert
void register_classical_planners(PlannerRegistry& registry);   // ego-planner, fast-planner
void register_onnx_planners(PlannerRegistry& registry);        // onnx:FILE
// NAME and FILE.pt (refused by name without LibTorch); its errors list `registry`'s names, so the
// registry must outlive its entries' use (as builtin_planners' does).
void register_model_planners(PlannerRegistry& registry);

// Where model names are looked up: `given` where not empty (--models-dir, models_dir=), else
// $SAGA_MODELS_DIR, else ./models where it exists, else the models of the install this code runs
// from (PREFIX/share/saga/models above the program or Python's extension), else the source tree's
// this build was made from, else the configured install prefix's; "models" when none exists (a
// name's error then says where it looked).
std::string find_models_dir(const std::string& given = "");
// The folders find_models_dir("") tries after $SAGA_MODELS_DIR, in order, for messages.
std::vector<std::string> models_dir_candidates();

// The known name closest to `name` by edit distance, or "" when none is within a third of its length.
std::string closest_name(const std::string& name, const std::vector<std::string>& known);

}  // namespace saga::plan
