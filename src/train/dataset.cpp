#include "saga/train/dataset.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/core/parallel.hpp"
#include "saga/core/random.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"
#include "saga/world/map_io.hpp"
#include "depth_store.hpp"
#include "sample_file.hpp"

namespace saga::train {

namespace fs = std::filesystem;

namespace {

using detail::kSampleMagic;
using detail::kSampleVersion;
using detail::read_sample_records;
using detail::SampleHeader;
using detail::SampleRecord;

std::string map_name(int m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "map_%04d", m);
  return buf;
}

std::string config_yaml(const DatasetConfig& c, const world::CameraConfig& cam) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "dataset" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "maps" << YAML::Value << c.maps;
  out << YAML::Key << "samples_per_map" << YAML::Value << c.samples_per_map;
  out << YAML::Key << "seed" << YAML::Value << c.seed;
  out << YAML::Key << "map_size_x_m" << YAML::Value << c.map_size_x_m;
  out << YAML::Key << "map_size_y_m" << YAML::Value << c.map_size_y_m;
  out << YAML::Key << "z_max_m" << YAML::Value << c.z_max_m;
  out << YAML::Key << "pillar_density_min" << YAML::Value << c.pillar_density_min;
  out << YAML::Key << "pillar_density_max" << YAML::Value << c.pillar_density_max;
  out << YAML::Key << "forest_density_min" << YAML::Value << c.forest_density_min;
  out << YAML::Key << "forest_density_max" << YAML::Value << c.forest_density_max;
  out << YAML::Key << "forest_fraction" << YAML::Value << c.forest_fraction;
  out << YAML::Key << "pose_margin_m" << YAML::Value << c.pose_margin_m;
  out << YAML::Key << "pose_z_min_m" << YAML::Value << c.pose_z_min_m;
  out << YAML::Key << "pose_z_max_m" << YAML::Value << c.pose_z_max_m;
  out << YAML::Key << "min_clearance_m" << YAML::Value << c.min_clearance_m;
  out << YAML::Key << "attitude_sigma_deg" << YAML::Value << c.attitude_sigma_deg;
  out << YAML::Key << "esdf_resolution_m" << YAML::Value << c.esdf_resolution_m;
  out << YAML::Key << "esdf_above_m" << YAML::Value << c.esdf_above_m;
  out << YAML::Key << "png_compression" << YAML::Value << c.png_compression;
  out << YAML::EndMap;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << cam.intrinsics.width;
  out << YAML::Key << "height" << YAML::Value << cam.intrinsics.height;
  out << YAML::Key << "hfov_deg" << YAML::Value << cam.intrinsics.hfov_deg;
  out << YAML::Key << "max_range_m" << YAML::Value << cam.max_range_m;
  out << YAML::Key << "pitch_deg" << YAML::Value << cam.pitch_deg;
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void append(std::string& s, const void* p, size_t n) { s.append(static_cast<const char*>(p), n); }

// Builds one map's files; returns the bytes written.
std::int64_t build_map(const DatasetConfig& c, const world::CameraConfig& cam, const std::string& dir, int m,
                       std::atomic<std::int64_t>& samples_done) {
  const MapPlan plan = plan_map(c, m);
  const world::MapSpec spec = make_map(c, plan);
  const world::GeometricWorld world(spec);
  const world::EsdfGrid esdf = build_training_esdf(c, world);
  const std::string base = map_name(m);
  world::save_map(spec, dir + "/maps/" + base + ".yaml");
  esdf.save(dir + "/maps/" + base + ".esdf");

  const world::DepthCamera camera(cam);
  Rng rng(plan.pose_seed);
  std::string blob;
  SampleHeader h{};
  std::memcpy(h.magic, kSampleMagic, 8);
  h.version = kSampleVersion;
  h.count = static_cast<std::uint32_t>(c.samples_per_map);
  h.width = static_cast<std::uint32_t>(cam.intrinsics.width);
  h.height = static_cast<std::uint32_t>(cam.intrinsics.height);
  h.map_seed = plan.generator_seed;
  append(blob, &h, sizeof(h));
  world::DepthImage img;
  for (int s = 0; s < c.samples_per_map; ++s) {
    const Pose pose = draw_training_pose(c, spec, world, rng, "dataset map " + std::to_string(m));
    camera.render_into(world, pose, img);
    const std::string png = world::encode_depth_png_mm(img, c.png_compression);
    const double p6[6] = {pose.position.x(), pose.position.y(), pose.position.z(),
                          pose.yaw_rad,      pose.pitch_rad,    pose.roll_rad};
    append(blob, p6, sizeof(p6));
    const std::uint32_t n = static_cast<std::uint32_t>(png.size());
    append(blob, &n, 4);
    blob += png;
    ++samples_done;
  }
  write_file_atomically(dir + "/samples/" + base + ".bin", blob);
  return static_cast<std::int64_t>(blob.size()) + static_cast<std::int64_t>(esdf.data().size() * 4);
}

// A map an earlier run finished: its sample file holds `expected` samples that all decode, and
// its ESDF loads. Anything less is made again.
bool map_complete(const std::string& dir, const std::string& name, int expected, int width, int height,
                  std::uint64_t seed) {
  const std::string path = dir + "/samples/" + name + ".bin";
  if (!fs::is_regular_file(path) || !fs::is_regular_file(dir + "/maps/" + name + ".esdf")) return false;
  try {
    SampleHeader h{};
    const auto records = read_sample_records(read_file(path, "dataset sample file"), path, width, height, true, &h);
    if (static_cast<int>(records.size()) != expected || h.map_seed != seed) return false;
    (void)world::EsdfGrid::load(dir + "/maps/" + name + ".esdf");
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace

DatasetConfig read_dataset_config(const Config& config) {
  DatasetConfig c;
  SectionReader(config.section("dataset"), config.source() + ": dataset")
      .field("maps", c.maps)
      .field("samples_per_map", c.samples_per_map)
      .field("seed", c.seed)
      .field("map_size_x_m", c.map_size_x_m)
      .field("map_size_y_m", c.map_size_y_m)
      .field("z_max_m", c.z_max_m)
      .field("pillar_density_min", c.pillar_density_min)
      .field("pillar_density_max", c.pillar_density_max)
      .field("forest_density_min", c.forest_density_min)
      .field("forest_density_max", c.forest_density_max)
      .field("forest_fraction", c.forest_fraction)
      .field("pose_margin_m", c.pose_margin_m)
      .field("pose_z_min_m", c.pose_z_min_m)
      .field("pose_z_max_m", c.pose_z_max_m)
      .field("min_clearance_m", c.min_clearance_m)
      .field("attitude_sigma_deg", c.attitude_sigma_deg)
      .field("esdf_resolution_m", c.esdf_resolution_m)
      .field("esdf_above_m", c.esdf_above_m)
      .field("png_compression", c.png_compression)
      .field("threads", c.threads)
      .finish();
  return c;
}

DatasetSummary generate_dataset(const DatasetConfig& c, const world::CameraConfig& cam, const std::string& dir,
                                const std::function<void(const DatasetProgress&)>& progress) {
  if (c.maps < 1 || c.samples_per_map < 1)
    throw error("dataset needs --maps >= 1 and --samples-per-map >= 1, got ", c.maps, " and ", c.samples_per_map);
  if (!(c.pose_z_max_m > c.pose_z_min_m) || !(c.min_clearance_m >= 0.0))
    throw error("dataset pose height range and clearance are invalid");
  if (!(c.pose_margin_m >= 0.0) || !(2 * c.pose_margin_m < std::min(c.map_size_x_m, c.map_size_y_m)))
    throw error("dataset.pose_margin_m must be >= 0 and leave room inside the ", c.map_size_x_m, " x ", c.map_size_y_m,
                " m map, got ", c.pose_margin_m);
  if (!(c.esdf_above_m >= 0.0) || !std::isfinite(c.esdf_above_m))
    throw error("dataset.esdf_above_m must be finite and >= 0, got ", c.esdf_above_m);
  cam.validate();
  fs::create_directories(dir + "/maps");
  fs::create_directories(dir + "/samples");
  const std::string cfg = config_yaml(c, cam);
  const std::string cfg_path = dir + "/config.yaml";
  if (fs::exists(cfg_path)) {
    if (read_file(cfg_path, "dataset configuration") != cfg)
      throw error("folder '", dir, "' holds a dataset made with another configuration (", cfg_path,
                  "); use a new --out folder or delete it");
  } else {
    write_file_atomically(cfg_path, cfg);
  }
  const auto t0 = std::chrono::steady_clock::now();
  DatasetSummary summary;
  std::vector<int> todo;
  for (int m = 0; m < c.maps; ++m) {
    if (map_complete(dir, map_name(m), c.samples_per_map, cam.intrinsics.width, cam.intrinsics.height,
                     plan_map(c, m).generator_seed)) {
      ++summary.maps_reused;
    } else {
      todo.push_back(m);
    }
  }
  std::atomic<std::int64_t> samples_done{static_cast<std::int64_t>(summary.maps_reused) * c.samples_per_map};
  std::atomic<int> maps_done{summary.maps_reused};
  std::atomic<std::int64_t> bytes{0};
  const std::int64_t total = static_cast<std::int64_t>(c.maps) * c.samples_per_map;
  const auto report = [&] {
    if (progress)
      progress({maps_done.load(), c.maps, samples_done.load(), total,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
  };
  try {
    parallel_for(static_cast<int>(todo.size()), c.threads, [&](int k, int) {
      bytes += build_map(c, cam, dir, todo[static_cast<size_t>(k)], samples_done);
      ++maps_done;
    }, report);
  } catch (const std::exception& e) {
    throw error("dataset generation failed: ", e.what());
  }
  report();

  // Manifest: everything a reader needs to know, written last.
  std::int64_t total_bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) total_bytes += static_cast<std::int64_t>(e.file_size());
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "saga-dataset";
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "samples" << YAML::Value << total;
  out << YAML::Key << "bytes" << YAML::Value << total_bytes;
  out << YAML::Key << "depth" << YAML::Value << "16-bit PNG, millimetres, 0 = no return";
  out << YAML::Key << "maps" << YAML::Value << YAML::BeginSeq;
  for (int m = 0; m < c.maps; ++m) {
    const MapPlan p = plan_map(c, m);
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << map_name(m);
    out << YAML::Key << "generator" << YAML::Value << p.generator;
    out << YAML::Key << "seed" << YAML::Value << p.generator_seed;
    out << YAML::Key << "density_per_m2" << YAML::Value << p.density;
    out << YAML::Key << "samples" << YAML::Value << c.samples_per_map << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  write_file_atomically(dir + "/manifest.yaml", cfg + std::string(out.c_str()) + "\n");
  summary.samples = total;
  summary.bytes = total_bytes;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

bool dataset_complete(const DatasetConfig& c, const world::CameraConfig& cam, const std::string& dir) {
  const std::string cfg_path = dir + "/config.yaml";
  if (!fs::exists(cfg_path)) return false;
  if (read_file(cfg_path, "dataset configuration") != config_yaml(c, cam))
    throw error("folder '", dir, "' holds a dataset made with another configuration (", cfg_path,
                "); use a new folder or delete it");
  return fs::exists(dir + "/manifest.yaml");
}

Dataset Dataset::open(const std::string& dir, const std::vector<int>& only, DepthSource depth) {
  const std::string mpath = dir + "/manifest.yaml";
  if (!fs::exists(mpath))
    throw error("dataset '", dir, "' has no manifest.yaml (not a dataset, or its generation did not finish: rerun "
                "saga dataset with the same arguments to complete it)");
  Dataset d;
  YAML::Node root;
  try {
    d.manifest_ = read_file(mpath, "dataset manifest");
    root = YAML::Load(d.manifest_);
  } catch (const YAML::Exception& e) {
    throw error("dataset manifest '", mpath, "' is not valid YAML: ", e.what());
  }
  // Every value read in one place, so that a manifest of the wrong shape is named, not a
  // YAML exception.
  try {
    if (!root.IsMap() || !root["format"] || root["format"].as<std::string>("") != "saga-dataset")
      throw error("'", mpath, "' is not a saga dataset manifest");
    d.width_ = root["camera"]["width"].as<int>(0);
    d.height_ = root["camera"]["height"].as<int>(0);
    d.max_range_m_ = root["camera"]["max_range_m"].as<double>(20.0);
    if (d.width_ < 1 || d.width_ > 4096 || d.height_ < 1 || d.height_ > 4096)
      throw error("dataset manifest '", mpath, "': camera size ", d.width_, "x", d.height_,
                  " is out of range [1, 4096] pixels a side");
    if (!(d.max_range_m_ > 0.0 && d.max_range_m_ <= 1000.0))
      throw error("dataset manifest '", mpath, "': camera.max_range_m ", d.max_range_m_, " is out of range (0, 1000] m");
    const YAML::Node maps = root["maps"];
    if (!maps || !maps.IsSequence() || maps.size() == 0) throw error("dataset manifest '", mpath, "' lists no maps");
    std::vector<int> chosen = only;
    if (chosen.empty())
      for (size_t m = 0; m < maps.size(); ++m) chosen.push_back(static_cast<int>(m));
    for (size_t j = 0; j < chosen.size(); ++j) {
      if (chosen[j] < 0 || static_cast<size_t>(chosen[j]) >= maps.size())
        throw error("dataset '", dir, "' has ", maps.size(), " maps, no map ", chosen[j]);
      const size_t m = static_cast<size_t>(chosen[j]);
      const std::string name = maps[m]["name"].as<std::string>();
      if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos)
        throw error("dataset manifest '", mpath, "': map name '", name, "' is not a file name in the dataset");
      d.map_seeds_.push_back(maps[m]["seed"].as<std::uint64_t>());
      d.esdfs_.push_back(world::EsdfGrid::load(dir + "/maps/" + name + ".esdf"));
      const std::string spath = dir + "/samples/" + name + ".bin";
      const detail::FileStamp stamp = detail::file_stamp(spath);
      std::string blob;  // the sample file's bytes, read only where they are needed
      const auto read_blob = [&]() -> const std::string& {
        if (blob.empty()) {
          blob = read_file(spath, "dataset sample file");
          if (blob.size() != stamp.bytes)  // replaced between the stamp and the read: its records would not fit
            throw error("dataset sample file '", spath, "' changed while it was read; run again");
        }
        return blob;
      };
      const std::string key = spath + " " + std::to_string(d.width_) + "x" + std::to_string(d.height_);
      const auto records_ptr = detail::sample_records(key, stamp, [&] {
        return read_sample_records(read_blob(), spath, d.width_, d.height_, /*decode=*/false);
      });
      const std::vector<SampleRecord>& records = *records_ptr;
      for (size_t k = 0; k < records.size(); ++k) {
        Entry e;
        e.map = static_cast<int>(j);
        e.pose = records[k].pose;
        e.offset = depth == DepthSource::kStore ? k : records[k].offset;
        e.size = depth == DepthSource::kStore ? 0 : records[k].size;
        d.index_.push_back(e);
      }
      if (depth == DepthSource::kStore) {  // the store, made once; the sample file's PNGs not kept
        const std::string store = dir + "/depth/" + name + ".u16";
        if (!fs::exists(store)) {
          try {
            Store::make(store, spath, read_blob(), records, d.width_, d.height_);
          } catch (const std::exception& e) {
            throw error("cannot make the depth store '", store, "' (", e.what(), "): the dataset's folder must be "
                        "writable for it, or set train.depth_store: false to decode the PNGs at every step instead");
          }
        }
        d.stores_.push_back(std::make_shared<const Store>(store, spath, stamp, read_blob, records.size(), d.width_, d.height_));
      } else {
        read_blob();
        d.blobs_.push_back(std::move(blob));
      }
    }
  } catch (const YAML::Exception& e) {
    throw error("dataset manifest '", mpath, "' has a value of the wrong type or shape: ", e.what());
  }
  return d;
}

Sample Dataset::sample(std::int64_t i) const {
  if (i < 0 || i >= size()) throw error("sample index ", i, " outside [0, ", size(), ")");
  const Entry& e = index_[static_cast<size_t>(i)];
  Sample s;
  s.map = e.map;
  s.pose = e.pose;
  if (!stores_.empty()) {
    stores_[static_cast<size_t>(e.map)]->image(e.offset, s.depth);
    return s;
  }
  s.depth = world::decode_depth_png_mm(blobs_[static_cast<size_t>(e.map)].data() + e.offset, e.size,
                                       "dataset sample " + std::to_string(i))
                .depth;
  return s;
}

}  // namespace saga::train
