#include "saga/core/config.hpp"
#include "saga/core/file_io.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace saga {

const char* version() { return SAGA_VERSION_STRING; }

namespace {

void merge_into(YAML::Node target, const YAML::Node& source) {
  for (const auto& kv : source) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsMap() && target[key] && target[key].IsMap()) {
      merge_into(target[key], kv.second);
    } else {
      target[key] = YAML::Clone(kv.second);
    }
  }
}

// The top-level sections of configs/default.yaml, each read by the module that owns it
// (tests/core/test_config.cpp checks that the two lists agree). A name outside it is a typo.
const std::vector<std::string>& known_sections() {
  static const std::vector<std::string> names = {
      "lattice", "limits", "camera", "pillars", "forest", "rings", "walls",     "esdf",
      "model",   "cost",   "augment", "dataset", "bank", "train", "closed_loop", "episode", "arrival", "check", "guide",
      "quadrotor", "controller", "map", "ego", "fast", "sensors", "depth_filter"};
  return names;
}

void check_section_name(const std::string& name, const std::string& where) {
  const auto& names = known_sections();
  if (std::find(names.begin(), names.end(), name) != names.end()) return;
  std::string expected;
  for (const auto& n : names) expected += (expected.empty() ? "" : ", ") + n;
  throw error(where, ": unknown section '", name, "' (expected one of: ", expected, ")");
}

// A key twice in one map: yaml-cpp keeps the first silently; refused here, with its path.
void refuse_duplicate_keys(const YAML::Node& node, const std::string& path, const std::string& source) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) refuse_duplicate_keys(node[i], path + "[" + std::to_string(i) + "]", source);
    return;
  }
  if (!node.IsMap()) return;
  std::vector<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : YAML::Dump(kv.first);
    const std::string at = path.empty() ? key : path + "." + key;
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw error("config '", source, "': key '", at, "' is given twice (each key once; the second would be ignored)");
    seen.push_back(key);
    refuse_duplicate_keys(kv.second, at, source);
  }
}

}  // namespace

const std::vector<std::string>& Config::sections() { return known_sections(); }

Config Config::load(const std::string& path) {
  return from_string(read_file(path, "config file"), path);
}

Config Config::from_string(const std::string& yaml_text, const std::string& source_name) {
  Config c;
  c.source_ = source_name;
  try {
    YAML::Node n = YAML::Load(yaml_text);
    if (n.IsNull()) return c;
    if (!n.IsMap()) throw error("config '", source_name, "' must be a YAML map of sections at the top level");
    refuse_duplicate_keys(n, "", source_name);
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) throw error("config '", source_name, "': a section name must be a plain word");
      check_section_name(kv.first.as<std::string>(), "config '" + source_name + "'");
    }
    c.root_ = n;
  } catch (const YAML::Exception& e) {
    throw error("config '", source_name, "' is not valid YAML: ", e.what());
  }
  return c;
}

void Config::merge(const Config& other) {
  merge_into(root_, other.root_);
  source_ += " + " + other.source_;
}

void Config::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw error("override '", assignment, "' must look like section.key=value");
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw error("override '", assignment, "': value is not valid YAML: ", e.what());
  }
  refuse_duplicate_keys(parsed, assignment.substr(0, eq), "--set " + assignment);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw error("override '", assignment, "' has an empty key part");
    parts.push_back(part);
  }
  check_section_name(parts.front(), "override '" + assignment + "'");
  if (parts.size() < 2) throw error("override '", assignment, "' must name a key inside the section: section.key=value");
  // Descend with fresh node handles: assigning to a yaml-cpp node reference rebinds it.
  std::vector<YAML::Node> chain{root_};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child = chain.back()[parts[i]];
    if (!child || !child.IsMap()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child = chain.back()[parts[i]];
    }
    chain.push_back(child);
  }
  chain.back()[parts.back()] = parsed;
  source_ += " + --set " + assignment;
}

YAML::Node Config::section(const std::string& name) const {
  const YAML::Node n = root_[name];
  if (!n) return YAML::Node(YAML::NodeType::Map);
  if (!n.IsMap()) throw error("config ", source_, ": section '", name, "' must be a map");
  return n;
}

std::string Config::dump() const { return YAML::Dump(root_); }

SectionReader::SectionReader(const YAML::Node& node, std::string context)
    : node_(node), context_(std::move(context)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) throw error(context_, " must be a YAML map");
}

void SectionReader::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    bool known = false;
    for (const auto& c : claimed_) known = known || c == key;
    if (!known) {
      std::string expected;
      for (const auto& c : claimed_) expected += (expected.empty() ? "" : ", ") + c;
      throw error(context_, ": unknown key '", key, "' (expected one of: ", expected, ")");
    }
  }
}

LatticeConfig read_lattice(const Config& config) {
  LatticeConfig c;
  SectionReader(config.section("lattice"), config.source() + ": lattice")
      .field("rows", c.rows)
      .field("cols", c.cols)
      .field("yaw_span_deg", c.yaw_span_deg)
      .field("pitch_span_deg", c.pitch_span_deg)
      .field("refine_yaw_deg", c.refine_yaw_deg)
      .field("refine_pitch_deg", c.refine_pitch_deg)
      .field("radius_m", c.radius_m)
      .finish();
  c.validate();
  return c;
}

MotionLimits read_motion_limits(const Config& config) {
  MotionLimits m;
  SectionReader(config.section("limits"), config.source() + ": limits")
      .field("max_speed_mps", m.max_speed_mps)
      .field("max_accel_mps2", m.max_accel_mps2)
      .finish();
  m.validate();
  return m;
}

std::string default_config_dir() {
  if (const char* env = std::getenv("SAGA_CONFIG_DIR"); env && *env) return env;
#ifdef SAGA_SOURCE_CONFIG_DIR
  if (std::filesystem::exists(SAGA_SOURCE_CONFIG_DIR)) return SAGA_SOURCE_CONFIG_DIR;
#endif
#ifdef SAGA_INSTALL_CONFIG_DIR
  return SAGA_INSTALL_CONFIG_DIR;
#else
  return "configs";
#endif
}

}  // namespace saga
