#include "saga/world/map_io.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/point_cloud_world.hpp"

namespace saga::world {

void MapSpec::validate() const {
  if (!bounds.min.allFinite() || !bounds.max.allFinite() || !(bounds.max.array() > bounds.min.array()).all())
    throw error("map bounds must be finite with max > min, got min (", bounds.min.transpose(), ") max (",
                bounds.max.transpose(), ")");
  require_finite(start, "map start");
  require_finite(goal, "map goal");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    try {
      world::validate(obstacles[i]);
    } catch (const Error& e) {
      throw error("obstacle ", i, " (", type_name(obstacles[i]), "): ", e.what());
    }
  }
}

namespace {

constexpr int kMapFormatVersion = 1;

void emit_vec(YAML::Emitter& out, const Vec3& v) {
  out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

Vec3 read_vec(const YAML::Node& n, const std::string& what) {
  if (!n || !n.IsSequence() || n.size() != 3) throw error(what, " must be a list of 3 numbers");
  try {
    return Vec3(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
  } catch (const YAML::Exception&) {
    throw error(what, " must be a list of 3 numbers, got ", YAML::Dump(n));
  }
}

double read_num(const YAML::Node& n, const char* key, const std::string& what) {
  const YAML::Node v = n[key];
  if (!v) throw error(what, ": missing key '", key, "'");
  try {
    return v.as<double>();
  } catch (const YAML::Exception&) {
    throw error(what, ": '", key, "' must be a number, got ", YAML::Dump(v));
  }
}

}  // namespace

std::string map_to_yaml(const MapSpec& spec) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "saga-map";
  out << YAML::Key << "version" << YAML::Value << kMapFormatVersion;
  out << YAML::Key << "generator" << YAML::Value << spec.generator;
  out << YAML::Key << "seed" << YAML::Value << spec.seed;
  out << YAML::Key << "bounds" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "min" << YAML::Value;
  emit_vec(out, spec.bounds.min);
  out << YAML::Key << "max" << YAML::Value;
  emit_vec(out, spec.bounds.max);
  out << YAML::EndMap;
  out << YAML::Key << "start" << YAML::Value;
  emit_vec(out, spec.start);
  out << YAML::Key << "goal" << YAML::Value;
  emit_vec(out, spec.goal);
  out << YAML::Key << "ground" << YAML::Value << spec.ground;
  // The count lets a reader tell a complete file from one cut short between two obstacles.
  out << YAML::Key << "obstacle_count" << YAML::Value << spec.obstacles.size();
  out << YAML::Key << "obstacles" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : spec.obstacles) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "type" << YAML::Value << type_name(o);
    if (const auto* c = std::get_if<Cylinder>(&o)) {
      out << YAML::Key << "base" << YAML::Value;
      emit_vec(out, c->base);
      out << YAML::Key << "top" << YAML::Value;
      emit_vec(out, c->top);
      out << YAML::Key << "radius" << YAML::Value << c->radius;
    } else if (const auto* b = std::get_if<Box>(&o)) {
      out << YAML::Key << "center" << YAML::Value;
      emit_vec(out, b->center);
      out << YAML::Key << "half_extent" << YAML::Value;
      emit_vec(out, b->half_extent);
      out << YAML::Key << "yaw" << YAML::Value << b->yaw_rad;
    } else if (const auto* r = std::get_if<Ring>(&o)) {
      out << YAML::Key << "center" << YAML::Value;
      emit_vec(out, r->center);
      out << YAML::Key << "yaw" << YAML::Value << r->yaw_rad;
      out << YAML::Key << "semi_axis_h" << YAML::Value << r->semi_axis_h;
      out << YAML::Key << "semi_axis_v" << YAML::Value << r->semi_axis_v;
      out << YAML::Key << "tube_radius" << YAML::Value << r->tube_radius;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

MapSpec map_from_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw error("map file '", source, "' is not valid YAML: ", e.what());
  }
  if (!root.IsMap() || !root["format"] || root["format"].as<std::string>("") != "saga-map")
    throw error("map file '", source, "' is not a saga map (expected 'format: saga-map' at the top)");
  const int version = root["version"] ? root["version"].as<int>(-1) : -1;
  if (version != kMapFormatVersion)
    throw error("map file '", source, "' has format version ", version, ", this build reads version ",
                kMapFormatVersion);
  MapSpec spec;
  const std::string ctx = "map file '" + source + "'";
  try {
    spec.generator = root["generator"].as<std::string>("custom");
    spec.seed = root["seed"].as<std::uint64_t>(0);
    if (!root["bounds"]) throw error(ctx, ": missing 'bounds'");
    spec.bounds.min = read_vec(root["bounds"]["min"], ctx + ": bounds.min");
    spec.bounds.max = read_vec(root["bounds"]["max"], ctx + ": bounds.max");
    spec.start = read_vec(root["start"], ctx + ": start");
    spec.goal = read_vec(root["goal"], ctx + ": goal");
    spec.ground = root["ground"].as<bool>(true);
  } catch (const YAML::Exception& e) {
    throw error(ctx, ": ", e.what());
  }
  const YAML::Node obs = root["obstacles"];
  if (obs && !obs.IsSequence()) throw error(ctx, ": 'obstacles' must be a list");
  for (size_t i = 0; obs && i < obs.size(); ++i) {
    const YAML::Node n = obs[i];
    const std::string what = ctx + ": obstacle " + std::to_string(i);
    if (!n.IsMap() || !n["type"]) throw error(what, ": must be a map with a 'type'");
    const std::string type = n["type"].as<std::string>("");
    if (type == "cylinder") {
      spec.obstacles.emplace_back(Cylinder{read_vec(n["base"], what + ".base"), read_vec(n["top"], what + ".top"),
                                           read_num(n, "radius", what)});
    } else if (type == "box") {
      spec.obstacles.emplace_back(Box{read_vec(n["center"], what + ".center"),
                                      read_vec(n["half_extent"], what + ".half_extent"), read_num(n, "yaw", what)});
    } else if (type == "ring") {
      spec.obstacles.emplace_back(Ring{read_vec(n["center"], what + ".center"), read_num(n, "yaw", what),
                                       read_num(n, "semi_axis_h", what), read_num(n, "semi_axis_v", what),
                                       read_num(n, "tube_radius", what)});
    } else {
      throw error(what, ": unknown type '", type, "' (expected cylinder, box or ring)");
    }
  }
  // Optional for hand-written maps; saga writes it before the list, so a cut file still has it.
  const long long expected = root["obstacle_count"] ? root["obstacle_count"].as<long long>(-1)
                                                    : static_cast<long long>(spec.obstacles.size());
  if (expected != static_cast<long long>(spec.obstacles.size()))
    throw error(ctx, ": holds ", spec.obstacles.size(), " obstacles but obstacle_count says ", expected,
                " (truncated or edited file?)");
  try {
    spec.validate();
  } catch (const Error& e) {
    throw error(ctx, ": ", e.what());
  }
  return spec;
}

void save_map(const MapSpec& spec, const std::string& path) { write_file_atomically(path, map_to_yaml(spec)); }

MapSpec load_map(const std::string& path) {
  return map_from_yaml(read_file(path, "map file"), path);
}

LoadedWorld load_world(const std::string& path, double voxel_m, bool ground) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  LoadedWorld lw;
  if (ext == ".yaml" || ext == ".yml") {
    lw.spec = load_map(path);
    lw.world = std::make_unique<GeometricWorld>(lw.spec);
    lw.exact = true;
  } else if (ext == ".pcd" || ext == ".ply") {
    auto cloud = std::make_unique<PointCloudWorld>(read_point_cloud(path), voxel_m, ground);
    lw.spec.generator = "point-cloud:" + path;
    lw.spec.bounds = cloud->bounds();
    lw.spec.ground = ground;
    lw.spec.start = 0.5 * (lw.spec.bounds.min + lw.spec.bounds.max);
    lw.spec.goal = lw.spec.start;
    lw.world = std::move(cloud);
  } else {
    throw error("map '", path, "': unknown extension '", ext, "' (expected .yaml, .yml, .pcd or .ply)");
  }
  return lw;
}

}  // namespace saga::world
