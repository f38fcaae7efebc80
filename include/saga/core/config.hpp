#pragma once
// YAML configuration: a tree loaded from files under configs/ with overrides from the command
// line (`--set camera.width=320`), read into typed structs by strict section readers that name
// the file and key of any bad or unknown value.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/error.hpp"

namespace saga {

class Config {
 public:
  Config() : root_(YAML::NodeType::Map) {}
  // Throws saga::Error naming the file when it is missing or not valid YAML.
  static Config load(const std::string& path);
  static Config from_string(const std::string& yaml_text, const std::string& source_name);

  // The top-level section names a file or --set may use; any other is refused by name.
  static const std::vector<std::string>& sections();

  // Overlays another file's keys (maps merge recursively, scalars and lists replace).
  void merge(const Config& other);
  // "section.key=value"; the value is parsed as YAML (numbers, lists [1, 2], strings).
  void set(const std::string& assignment);

  // The named top-level section (an empty map when absent).
  YAML::Node section(const std::string& name) const;
  const std::string& source() const { return source_; }
  std::string dump() const;

 private:
  YAML::Node root_;
  std::string source_ = "<defaults>";
};

// Reads the fields of one YAML map into a struct, keeping each field's default when the key is
// absent. finish() throws on keys that no field claimed, so typos never pass silently.
class SectionReader {
 public:
  SectionReader(const YAML::Node& node, std::string context);
  template <typename T>
  SectionReader& field(const char* key, T& value) {
    claimed_.emplace_back(key);
    if (!node_ || !node_.IsMap()) return *this;
    const YAML::Node v = node_[key];
    if (!v) return *this;
    try {
      value = v.as<T>();
    } catch (const YAML::Exception&) {
      throw error(context_, ".", key, ": cannot read value '", YAML::Dump(v), "' as the expected type");
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) throw error(context_, ".", key, ": ", value, " is not a finite number");
    }
    return *this;
  }
  // As above, and the value must lie in [lo, hi]: the error names the key and the range.
  template <typename T>
  SectionReader& field(const char* key, T& value, T lo, T hi) {
    field(key, value);
    if (!(value >= lo && value <= hi))
      throw error(context_, ".", key, ": ", value, " is out of range [", lo, ", ", hi, "]");
    return *this;
  }
  // The key is read by another reader of the same section: finish() accepts it.
  SectionReader& claim(const char* key) {
    claimed_.emplace_back(key);
    return *this;
  }
  void finish() const;

 private:
  YAML::Node node_;
  std::string context_;
  std::vector<std::string> claimed_;
};

LatticeConfig read_lattice(const Config& config);
MotionLimits read_motion_limits(const Config& config);

// Directory of the default configuration files: $SAGA_CONFIG_DIR, else the source tree's
// configs/ (for a build tree), else the installed share/saga/configs.
std::string default_config_dir();

}  // namespace saga
