#include "cli_common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/plan/stack/sections.hpp"
#include "saga/sim/sections.hpp"
#include "saga/world/sections.hpp"
#ifdef SAGA_WITH_TORCH
#include "saga/train/sections.hpp"
#endif
#include "saga/plan/stack/planner_registry.hpp"

namespace saga::cli {

std::string parse_error_message(const CLI::App& app, const CLI::ParseError& error, int argc, char** argv) {
  std::string what = error.what();
  for (char& c : what)
    if (c == '\n') c = ' ';
  // The subcommand the user meant: the first argument that is not an option.
  std::vector<std::string> subcommands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    subcommands.push_back(sub->get_name());
  std::string first;
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] != '-') {
      first = argv[i];
      break;
    }
  if (!first.empty() && std::find(subcommands.begin(), subcommands.end(), first) == subcommands.end()) {
    std::string list;
    for (const std::string& n : subcommands) list += (list.empty() ? "" : ", ") + n;
    const std::string near = plan::closest_name(first, subcommands);
    return "'" + first + "' is not a saga subcommand" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
           "; they are: " + list + " (saga --help)";
  }
  if (first.empty()) return what + " (saga --help lists the subcommands)";
  return what + " (saga " + first + " --help)";
}

void add_config_options(CLI::App& app, ConfigOptions& options) {
  app.add_option("--config", options.files, "YAML configuration file(s), merged in order (defaults: configs/)");
  app.add_option("--set", options.overrides, "override one configuration value: section.key=value (repeatable)");
}

void check_every_section(const Config& c) {
  // Each layer's sections by their modules' readers, as the subcommand that uses one calls them.
  world::check_world_sections(c);
  plan::check_planner_sections(c);
  sim::check_simulator_sections(c);
#ifdef SAGA_WITH_TORCH
  train::check_training_sections(c);
#endif
}

const CLI::Validator& seed_check() {
  static const CLI::Validator check(
      [](std::string& s) -> std::string {
        if (s.empty() || s.size() > 20 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
          return "a seed is a whole number >= 0, got '" + s + "'";
        return {};
      },
      "SEED");
  return check;
}

Config load_config(const ConfigOptions& options) {
  Config config;
  for (const auto& f : options.files) config.merge(Config::load(f));
  for (const auto& s : options.overrides) config.set(s);
  check_every_section(config);
  return config;
}

std::vector<double> parse_numbers(const std::string& text, const char* what, size_t min_count, size_t max_count) {
  std::vector<double> values;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v))
      throw error(what, " '", text, "': '", item, "' is not a finite number");
    values.push_back(v);
  }
  if (values.size() < min_count || values.size() > max_count)
    throw error(what, " '", text, "' has ", values.size(), " values, expected ",
                min_count == max_count ? std::to_string(min_count)
                                       : std::to_string(min_count) + " to " + std::to_string(max_count));
  return values;
}

Pose parse_pose_deg(const std::string& text) {
  const auto v = parse_numbers(text, "--pose X,Y,Z,YAW[,PITCH,ROLL]", 4, 6);
  Pose p;
  p.position = Vec3(v[0], v[1], v[2]);
  p.yaw_rad = deg2rad(v[3]);
  if (v.size() > 4) p.pitch_rad = deg2rad(v[4]);
  if (v.size() > 5) p.roll_rad = deg2rad(v[5]);
  return p;
}

bool progress_due(std::chrono::steady_clock::time_point& last, bool final_update) {
  static const bool terminal = ::isatty(2) != 0;
  const auto now = std::chrono::steady_clock::now();
  if (!final_update && now - last < (terminal ? std::chrono::milliseconds(250) : std::chrono::milliseconds(10000)))
    return false;
  last = now;
  return true;
}

void ensure_parent(const std::string& path) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
}

std::string joined_command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) line += (i ? " " : "") + std::string(argv[i]);
  return line;
}

Pose start_pose(const world::MapSpec& spec) {
  Pose p;
  p.position = spec.start;
  const Vec3 d = spec.goal - spec.start;
  p.yaw_rad = std::atan2(d.y(), d.x());
  return p;
}

}  // namespace saga::cli
