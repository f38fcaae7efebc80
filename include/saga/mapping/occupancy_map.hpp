#pragma once
// The local map the classical planners build from the depth camera (Ego-planner's and
// Fast-planner's grid map, Zhou et al. 2021 and 2019): a 0.1 m occupancy grid in a box that moves with
// the vehicle (a ring buffer: cells that leave the box are forgotten), fused from each depth frame
// by ray casting with log-odds, and inflated by the vehicle's radius.
//
// Fusion, per frame: every pixel (every `pixel_stride`-th of every `pixel_stride`-th row) with a
// depth in [depth_min_m, depth_max_m] gives a ray from the camera to its surface point; a pixel
// with no return, or beyond depth_max_m, gives a ray to max_ray_m that ends in free space
// (Ego-planner's depth filter); NaN, negative and nearer depths give none. A ray longer than
// max_ray_m is cut there and ends free. A ray is walked from its end back to the camera: its end
// cell is a hit when it ends on a surface, each cell after it a miss, and the walk stops at a cell
// another ray of the frame already walked through (Ego-planner's order: near the camera the rays
// share their cells). A cell takes one update per frame, a hit when it had at least as many hits
// as misses. Log-odds start unknown, are clamped to [logit(p_min), logit(p_max)], and a cell is
// occupied at >= logit(p_occupied). For planning, unknown space counts as free, as in Ego-planner.
// Inflation is kept as a count per cell, exact as cells turn occupied or free or leave the box;
// a cell entering the box starts uninflated (an occupied cell within the inflation of the old
// boundary, 10 m from the vehicle, does not reach it).
#include <cstdint>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/obstacles.hpp"

namespace saga::mapping {

struct OccupancyConfig {
  double resolution_m = 0.1;
  Vec3 size_m = Vec3(20, 20, 5);  // the box around the vehicle
  double p_hit = 0.65, p_miss = 0.35;
  double p_min = 0.12, p_max = 0.90;  // clamps
  double p_occupied = 0.80;
  double max_ray_m = 4.5;
  double depth_min_m = 0.2, depth_max_m = 5.0;
  int pixel_stride = 2;          // Ego-planner's skip_pixel
  double inflation_m = 0.25;     // the vehicle radius: occupied cells grow by this in every axis (a cube of voxels, <= 15)

  void validate() const;  // throws saga::Error naming the bad field (as map.KEY)
};

OccupancyConfig read_occupancy_config(const Config& config);  // section `map`

enum class Occupancy { kUnknown, kFree, kOccupied };

// Integer cell coordinates in the world (floor(p / resolution)).
using Cell = Eigen::Vector3i;

class OccupancyMap {
 public:
  explicit OccupancyMap(const OccupancyConfig& config = {});

  // Centres the box on `position` (world): cells that leave it are forgotten (unknown).
  void move_to(const Vec3& position);
  // Fuses one depth frame taken by `camera` from vehicle pose `body_pose` (world). Throws
  // saga::Error when the image's size is not the camera's. Returns the number of rays cast.
  int fuse(const world::DepthImage& depth, const world::CameraConfig& camera, const Pose& body_pose);
  // The same for a camera view given directly.
  int fuse(const world::DepthImage& depth, const world::PinholeView& view);

  // Sets a cell of the box as if fused to the clamp (occupied: p_max, free: p_min) or forgotten
  // (unknown), inflation included: hand-made maps for tests and scripted scenes. Throws
  // saga::Error for a cell outside the box.
  void set(const Cell& c, Occupancy o);

  Occupancy occupancy(const Vec3& p) const;  // kUnknown outside the box
  // Occupied after inflation: what a planner must not enter (unknown space is free).
  bool blocked(const Vec3& p) const;
  bool blocked(const Cell& c) const;
  bool occupied(const Cell& c) const;  // before inflation
  float log_odds(const Cell& c) const;  // kUnknownLogOdds when unknown or outside

  // Every column (x, y) of the box over the cells z0..z1 (clipped to the box): whether any of its
  // cells is occupied (before inflation), and whether any is known. Entry
  // (x - box_min().x()) * dims().y() + (y - box_min().y()) of `occupied` and `known` (resized to
  // dims().x() * dims().y()); all 0 when the band misses the box. One pass in the ring's order.
  void project_band(int z0, int z1, std::vector<unsigned char>& occupied, std::vector<unsigned char>& known) const;

  Cell cell_of(const Vec3& p) const;
  Vec3 centre_of(const Cell& c) const;
  bool in_box(const Cell& c) const;
  Cell box_min() const { return lo_; }  // the box's first cell
  Eigen::Vector3i dims() const { return n_; }
  world::Aabb box() const;             // in metres
  const OccupancyConfig& config() const { return config_; }

  static constexpr float kUnknownLogOdds = -1e9f;

 private:
  size_t index(const Cell& c) const;  // ring-buffer index of a cell in the box
  void visit(const Cell& c, size_t i, bool hit);  // a ray's mark for this frame (i: c's ring index)
  // One ray of a frame: `camera_cell` and `box` are the camera's cell and box() of the frame.
  void cast(const Vec3& camera, const Cell& camera_cell, const world::Aabb& box, const Vec3& point, bool surface);
  void inflate(const Cell& centre, int change);  // +-1 on the inflation count of the cube around centre
  // Keeps the column bits of ring index i (known, occupied) equal to log-odds l.
  void mark(size_t i, float l);


  OccupancyConfig config_;
  Eigen::Vector3i n_;        // box size in cells
  Cell lo_ = Cell::Zero();   // the box's first cell
  float l_hit_, l_miss_, l_min_, l_max_, l_occ_;  // log-odds
  std::vector<float> log_odds_;
  int inflation_cells_ = 0;                 // the inflation cube's half size
  std::vector<std::uint16_t> inflated_;    // occupied cells whose inflation cube holds this cell
  // This frame's rays, one bit per ring index: ended in the cell (a hit), walked through it (a
  // miss). A ray stops at a cell another walked through, so a cell takes one miss a frame at
  // most: the update's rule, a hit when hits >= misses, is a hit when it has any.
  std::vector<std::uint64_t> hit_bits_, miss_bits_;
  std::vector<std::uint32_t> touched_;        // ring indices this frame touched (once each)
  std::vector<Cell> touched_cells_;
  // Per ring column (x, y), one bit per ring z in words_ words: known (log-odds not unknown) and
  // occupied (before inflation), kept with log_odds_: a band's projection reads these, not the
  // column's floats.
  int words_ = 1;
  std::vector<std::uint64_t> known_bits_, occupied_bits_;
};

}  // namespace saga::mapping
