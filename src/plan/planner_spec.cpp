#include "saga/plan/planner_spec.hpp"

#include "saga/core/error.hpp"

namespace saga::plan {

namespace {

// Whether `name` ends with `suffix` (and has more before it); if so, removes it.
bool strip_suffix(std::string& name, const std::string& suffix) {
  if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  name.resize(name.size() - suffix.size());
  return true;
}

}  // namespace

PlannerSpec PlannerSpec::parse(const std::string& name) {
  PlannerSpec s;
  s.base = name;
  for (bool found = true; found;) {
    found = false;
    if (!s.check && strip_suffix(s.base, "+check")) s.check = found = true;
    if (!s.oracle && strip_suffix(s.base, "+oracle")) s.oracle = found = true;
    if (!s.guide && strip_suffix(s.base, "+guide")) s.guide = found = true;
  }
  if (s.base.empty() || s.base.find('+') != std::string::npos)
    throw error("planner name '", name, "' is not BASE[+oracle][+guide][+check] (BASE: expert, ego-planner, fast-planner, a model name, a .pt file or onnx:FILE)");
  if (s.is_onnx() && s.onnx_path().empty())
    throw error("planner name '", name, "': onnx:FILE needs the file (e.g. onnx:out/saga.onnx)");
  return s;
}

bool PlannerSpec::is_model_file() const {
  return base.find('/') != std::string::npos || (base.size() > 3 && base.compare(base.size() - 3, 3, ".pt") == 0);
}

std::string PlannerSpec::name() const {
  return base + (oracle ? "+oracle" : "") + (guide ? "+guide" : "") + (check ? "+check" : "");
}

std::string PlannerSpec::model_path(const std::string& models_dir) const {
  return is_model_file() ? base : models_dir + "/" + base + ".pt";
}

}  // namespace saga::plan
