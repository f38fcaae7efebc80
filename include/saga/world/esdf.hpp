#pragma once
// Signed distances on a regular grid, trilinear interpolation with gradient, binary files with
// a versioned header. Node (i, j, k) sits at origin + resolution * (i, j, k).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "saga/world/world.hpp"

namespace saga::world {

struct EsdfConfig {
  double resolution_m = 0.1;
  double margin_m = 1.0;     // added around the map bounds in x and y
  double z_margin_m = 0.5;   // added below and above the map bounds in z
  int threads = 0;           // 0 = all cores
};

struct DistanceSample {
  double distance = 0.0;       // m
  Vec3 gradient = Vec3::Zero();
};

class EsdfGrid {
 public:
  EsdfGrid() = default;
  EsdfGrid(const Vec3& origin, double resolution, const Eigen::Vector3i& dims);

  // The exact distance of `world` at every node of the grid over `region`.
  static EsdfGrid build(const World& world, const Aabb& region, const EsdfConfig& config);
  static EsdfGrid build(const World& world, const EsdfConfig& config);  // over world.bounds()

  // Trilinear interpolation; outside the grid the position is clamped onto it.
  DistanceSample sample(const Vec3& p) const;
  float at(int i, int j, int k) const { return data_[index(i, j, k)]; }
  float& at(int i, int j, int k) { return data_[index(i, j, k)]; }
  Vec3 node(int i, int j, int k) const { return origin_ + resolution_ * Vec3(i, j, k); }

  const Vec3& origin() const { return origin_; }
  double resolution() const { return resolution_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  const std::vector<float>& data() const { return data_; }
  size_t index(int i, int j, int k) const {
    return (static_cast<size_t>(k) * dims_.y() + j) * dims_.x() + i;
  }

  // Binary file: magic "SAGAESDF", format version, dims, origin, resolution, float32 data.
  void save(const std::string& path) const;  // atomic
  static EsdfGrid load(const std::string& path);
  static constexpr std::uint32_t kFormatVersion = 1;

 private:
  Vec3 origin_ = Vec3::Zero();
  double resolution_ = 0.1;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<float> data_;
};

}  // namespace saga::world

#include "saga/core/config.hpp"
namespace saga::world {
EsdfConfig read_esdf(const Config& config);
}  // namespace saga::world
