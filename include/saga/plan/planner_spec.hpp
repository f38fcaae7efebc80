#pragma once
// The grammar of a planner's name, which every layer that names planners shares (the flight stack,
// the benchmark's tables, the applications); the planners themselves are not needed for it.
#include <string>

namespace saga::plan {

// A planner's name: BASE[+oracle][+guide][+check], the suffixes in any order. BASE is "expert",
// "ego-planner", "fast-planner", onnx:FILE, a model name (models_dir/BASE.pt) or a model file (a
// path: ending in .pt or with a folder). parse() checks the grammar; which selections compose with
// which base is the registry's (saga/plan/stack/planner_registry.hpp).
struct PlannerSpec {
  std::string base;
  bool oracle = false;  // the base's candidates ranked by the training cost on the true map
  bool check = false;   // through the depth check, whatever check.enabled says
  bool guide = false;   // steered along a route over the map it fuses (saga/plan/guide/guided_planner.hpp)

  static PlannerSpec parse(const std::string& name);  // throws saga::Error for an empty or malformed name
  std::string name() const;                           // BASE with its suffixes, in the canonical order
  bool is_expert() const { return base == "expert"; }
  // BASE is onnx:FILE, a network exported by saga export, run by OpenCV's DNN module.
  bool is_onnx() const { return base.rfind("onnx:", 0) == 0; }
  std::string onnx_path() const { return is_onnx() ? base.substr(5) : std::string(); }
  bool is_model_file() const;                          // BASE ends in .pt or names a folder
  std::string model_path(const std::string& models_dir) const;
};

}  // namespace saga::plan
