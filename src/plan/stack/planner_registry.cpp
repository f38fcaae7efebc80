#include "saga/plan/stack/planner_registry.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "saga/core/error.hpp"

namespace saga::plan {

void PlannerRegistry::add(PlannerEntry entry) {
  for (const PlannerEntry& e : entries_)
    if (e.name == entry.name) throw error("planner registry: '", entry.name, "' is added twice");
  if (!entry.make) throw error("planner registry: '", entry.name, "' has no make");
  entries_.push_back(std::move(entry));
}

const PlannerEntry& PlannerRegistry::entry(const PlannerSpec& spec) const {
  const PlannerEntry* models = nullptr;
  for (const PlannerEntry& e : entries_) {
    if (e.name.empty()) {
      models = &e;
    } else if (e.name.back() == ':' ? spec.base.rfind(e.name, 0) == 0 : spec.base == e.name) {
      return e;
    }
  }
  if (!models) throw error("planner '", spec.base, "' is not known here; known: ", known_names_line(""));
  return *models;
}

void PlannerRegistry::check(const PlannerSpec& spec) const {
  const PlannerEntry& e = entry(spec);
  if (spec.oracle && !e.oracle) throw error("planner name '", spec.name(), "': ", e.no_oracle);
  if (spec.guide && !e.guide) throw error("planner name '", spec.name(), "': ", e.no_guide);
}

std::unique_ptr<Planner> PlannerRegistry::make(const PlannerSpec& spec, const FlightStackConfig& config,
                                               double speed_mps) const {
  check(spec);
  return entry(spec).make(spec, config, speed_mps);
}

std::vector<std::string> PlannerRegistry::known_names(const std::string& models_dir) const {
  std::vector<std::string> names;
  for (const PlannerEntry& e : entries_)
    if (!e.name.empty()) names.push_back(e.name.back() == ':' ? e.name + "FILE" : e.name);
  std::error_code ec;
  if (!models_dir.empty() && std::filesystem::is_directory(models_dir, ec))
    for (const auto& f : std::filesystem::directory_iterator(models_dir, ec))
      if (f.path().extension() == ".pt" && f.is_regular_file(ec)) names.push_back(f.path().stem().string());
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string PlannerRegistry::known_names_line(const std::string& models_dir) const {
  std::string line;
  for (const std::string& n : known_names(models_dir)) line += (line.empty() ? "" : ", ") + n;
  return line;
}

void PlannerRegistry::refuse_unknown_model(const PlannerSpec& spec, const std::string& models_dir) const {
  const std::string path = spec.model_path(models_dir);
  std::error_code ec;
  if (spec.is_model_file() || std::filesystem::exists(path, ec)) return;
  const std::string near = closest_name(spec.base, known_names(models_dir));
  std::string looked;
  for (const std::string& p : models_dir_candidates()) looked += (looked.empty() ? "" : ", ") + p;
  throw error("planner '", spec.base, "' is not known (no planner of that name and no model file ", path, ")",
              near.empty() ? "" : "; did you mean '" + near + "'?", " Known: ", known_names_line(models_dir),
              ". Models elsewhere: --models-dir DIR (without it $SAGA_MODELS_DIR where set, else the first of ", looked,
              " that exists), or the path to a .pt file");
}

namespace {

// PREFIX/share/saga/models of an install this code runs from: above the running program
// (PREFIX/bin/saga) or the shared object holding this function (Python's PREFIX/lib/.../saga/_saga*.so).
void add_installed_models(std::vector<std::string>& places) {
  namespace fs = std::filesystem;
  std::vector<fs::path> from;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) from.push_back(exe.parent_path());
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&add_installed_models), &info) != 0 && info.dli_fname && info.dli_fname[0] == '/')
    from.push_back(fs::path(info.dli_fname).parent_path());
  for (fs::path p : from)
    for (int up = 0; up < 6 && !p.empty(); ++up, p = p.parent_path()) {
      const fs::path models = p / "share" / "saga" / "models";
      if (fs::is_directory(models, ec)) {
        places.push_back(models.lexically_normal().string());
        break;
      }
      if (p == p.root_path()) break;
    }
}

}  // namespace

std::vector<std::string> models_dir_candidates() {
  std::vector<std::string> places;
  places.emplace_back("models");
  add_installed_models(places);
#ifdef SAGA_SOURCE_MODELS_DIR
  places.emplace_back(SAGA_SOURCE_MODELS_DIR);
#endif
#ifdef SAGA_INSTALL_MODELS_DIR
  places.emplace_back(SAGA_INSTALL_MODELS_DIR);
#endif
  return places;
}

std::string find_models_dir(const std::string& given) {
  if (!given.empty()) return given;
  std::error_code ec;
  const std::vector<std::string> places = models_dir_candidates();
  if (const char* env = std::getenv("SAGA_MODELS_DIR"); env && *env) return env;  // as told, even if missing
  for (const std::string& p : places)
    if (std::filesystem::is_directory(p, ec)) return p;
  return "models";
}

const PlannerRegistry& builtin_planners() {
  // Filled in place, once (the models' entry keeps a reference to the registry it is in).
  static PlannerRegistry registry;
  static const bool filled = [] {
    register_privileged_planners(registry);
    register_classical_planners(registry);
    register_onnx_planners(registry);
    register_model_planners(registry);
    return true;
  }();
  (void)filled;
  return registry;
}

std::string closest_name(const std::string& name, const std::vector<std::string>& known) {
  // Levenshtein distance, one row at a time.
  const auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diagonal = up;
      }
    }
    return row[b.size()];
  };
  std::string best;
  std::size_t best_d = name.size() / 3 + 1;  // at most a third of the name's letters wrong
  for (const std::string& k : known) {
    const std::size_t d = distance(name, k);
    if (d < best_d) best = k, best_d = d;
  }
  return best;
}

}  // namespace saga::plan
