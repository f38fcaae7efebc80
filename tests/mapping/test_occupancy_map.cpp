#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/error_message.hpp"

namespace saga::mapping {
namespace {

// A level camera at the origin looking along +x through a small image.
world::PinholeView small_view(int w = 17, int h = 9) {  // odd: the middle ray is along +x
  world::PinholeView v;
  v.width = w, v.height = h;
  v.fx = v.fy = w / 2.0;  // 90 deg horizontal field of view
  v.cx = w / 2.0, v.cy = h / 2.0;
  v.origin = Vec3(0.05, 0.05, 1.55);
  v.R_wo << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z forward = world x, x right = -y, y down = -z
  return v;
}

world::DepthImage flat(const world::PinholeView& v, float d) {
  world::DepthImage img;
  img.width = v.width, img.height = v.height;
  img.depth.assign(static_cast<size_t>(v.width) * v.height, d);
  return img;
}

OccupancyConfig dense_config() {
  OccupancyConfig c;
  c.pixel_stride = 1;
  c.inflation_m = 0.0;
  return c;
}

TEST(OccupancyMap, ARayMarksFreeSpaceAndItsEndOccupiedAfterEnoughHits) {
  OccupancyMap map(dense_config());
  map.move_to(Vec3(0, 0, 1.5));
  const world::PinholeView v = small_view();
  const world::DepthImage wall = flat(v, 3.0f);  // a wall 3 m ahead
  // A hit moves logit(0.12) by logit(0.65) per frame: occupied (logit(0.8)) after 6 frames.
  for (int f = 0; f < 5; ++f) map.fuse(wall, v);
  EXPECT_NE(map.occupancy(Vec3(3.05, 0.05, 1.55)), Occupancy::kOccupied);
  map.fuse(wall, v);
  EXPECT_EQ(map.occupancy(Vec3(3.05, 0.05, 1.55)), Occupancy::kOccupied);  // the centre ray's end
  for (double x : {0.5, 1.0, 2.0, 2.85}) EXPECT_EQ(map.occupancy(Vec3(x, 0.05, 1.55)), Occupancy::kFree) << x;
  EXPECT_EQ(map.occupancy(Vec3(3.5, 0.05, 1.55)), Occupancy::kUnknown);  // behind the wall
  EXPECT_EQ(map.occupancy(Vec3(-1.0, 0.05, 1.55)), Occupancy::kUnknown);  // behind the camera
  EXPECT_EQ(map.occupancy(Vec3(50, 0, 1.5)), Occupancy::kUnknown);        // outside the box
  // The wall goes away: free again after enough misses.
  const world::DepthImage none = flat(v, world::DepthImage::kNoHit);
  for (int f = 0; f < 10; ++f) map.fuse(none, v);
  EXPECT_EQ(map.occupancy(Vec3(3.05, 0.05, 1.55)), Occupancy::kFree);
  // No return: free out to max_ray_m (4.5 m), unknown beyond.
  EXPECT_EQ(map.occupancy(Vec3(4.35, 0.05, 1.55)), Occupancy::kFree);
  EXPECT_EQ(map.occupancy(Vec3(4.75, 0.05, 1.55)), Occupancy::kUnknown);
}

TEST(OccupancyMap, BadDepthMarksNoObstacle) {
  OccupancyMap map(dense_config());
  map.move_to(Vec3(0, 0, 1.5));
  const world::PinholeView v = small_view();
  EXPECT_EQ(map.fuse(flat(v, std::nanf("")), v), 0);  // NaN: no ray
  EXPECT_EQ(map.fuse(flat(v, 0.0f), v), 0);           // 0 (and nearer than 0.2 m): no ray
  EXPECT_EQ(map.fuse(flat(v, -1.0f), v), 0);
  EXPECT_EQ(map.fuse(flat(v, 0.1f), v), 0);
  for (int f = 0; f < 10; ++f) EXPECT_EQ(map.fuse(flat(v, 100.0f), v), v.width * v.height);  // beyond range: free rays
  for (int f = 0; f < 10; ++f) map.fuse(flat(v, 4.8f), v);  // within depth range but beyond the rays' 4.5 m
  Cell c;
  int occupied = 0;
  for (c.x() = map.box_min().x(); c.x() < map.box_min().x() + map.dims().x(); ++c.x())
    for (c.y() = map.box_min().y(); c.y() < map.box_min().y() + map.dims().y(); ++c.y())
      for (c.z() = map.box_min().z(); c.z() < map.box_min().z() + map.dims().z(); ++c.z()) occupied += map.occupied(c);
  EXPECT_EQ(occupied, 0);
  EXPECT_EQ(map.occupancy(Vec3(2, 0.05, 1.55)), Occupancy::kFree);
  world::DepthImage wrong = flat(v, 2.0f);
  wrong.width = 4;
  EXPECT_NE(saga::testing::error_message([&] { map.fuse(wrong, v); }).find("17x9"), std::string::npos);
}

TEST(OccupancyMap, APillarSeenFromTwoSidesIsFusedConsistently) {
  world::MapSpec spec;
  spec.bounds = {Vec3(-10, -10, 0), Vec3(10, 10, 5)};
  spec.ground = false;
  spec.obstacles.emplace_back(world::Cylinder{Vec3(0, 0, 0), Vec3(0, 0, 5), 0.4});
  const world::GeometricWorld w(spec);
  OccupancyConfig cfg = dense_config();
  OccupancyMap map(cfg);
  map.move_to(Vec3(0, 0, 1.5));
  const world::CameraConfig camera;
  for (double yaw_deg : {0.0, 180.0}) {  // from -x looking +x, then from +x looking -x
    Pose pose;
    pose.position = Vec3(yaw_deg == 0.0 ? -3.0 : 3.0, 0.0, 1.5);
    pose.yaw_rad = deg2rad(yaw_deg);
    const world::DepthImage d = world::DepthCamera(camera).render(w, pose);
    for (int f = 0; f < 8; ++f) map.fuse(d, camera, pose);
  }
  // Occupied cells lie on the surface (their centre within a cell's diagonal of it), on both
  // sides; free cells are outside the pillar.
  const double diag = cfg.resolution_m * std::sqrt(3.0);
  int front = 0, back = 0;
  Cell c;
  for (c.x() = -10; c.x() < 10; ++c.x())
    for (c.y() = -10; c.y() < 10; ++c.y())
      for (c.z() = 5; c.z() < 25; ++c.z()) {
        const Vec3 p = map.centre_of(c);
        if (map.occupied(c)) {
          EXPECT_LT(std::abs(w.distance(p)), diag) << p.transpose();
          (p.x() < 0 ? front : back) += 1;
        } else if (map.occupancy(p) == Occupancy::kFree) {
          EXPECT_GT(w.distance(p), -diag) << p.transpose();
        }
      }
  EXPECT_GT(front, 50);
  EXPECT_GT(back, 50);
}

TEST(OccupancyMap, TheRingBufferForgetsWhatLeavesTheBox) {
  OccupancyMap map(dense_config());
  map.move_to(Vec3(0, 0, 1.5));
  const world::PinholeView v = small_view();
  for (int f = 0; f < 8; ++f) map.fuse(flat(v, 3.0f), v);
  const Vec3 wall(3.05, 0.05, 1.55);
  ASSERT_EQ(map.occupancy(wall), Occupancy::kOccupied);
  map.move_to(Vec3(-5, 0, 1.5));  // 5 m back: the wall (8 m ahead of the new centre) stays in the 20 m box
  EXPECT_EQ(map.occupancy(wall), Occupancy::kOccupied);
  EXPECT_TRUE(map.box().contains(wall));
  map.move_to(Vec3(-12, 0, 1.5));  // the wall is 15 m away, outside: forgotten
  EXPECT_FALSE(map.box().contains(wall));
  map.move_to(Vec3(0, 0, 1.5));  // back: unknown, not remembered
  EXPECT_EQ(map.occupancy(wall), Occupancy::kUnknown);
  EXPECT_EQ(map.occupancy(Vec3(1.0, 0.05, 1.55)), Occupancy::kUnknown);
  // Far away and back in one step: everything forgotten.
  for (int f = 0; f < 8; ++f) map.fuse(flat(v, 3.0f), v);
  map.move_to(Vec3(500, 0, 1.5));
  map.move_to(Vec3(0, 0, 1.5));
  EXPECT_EQ(map.occupancy(wall), Occupancy::kUnknown);
  EXPECT_THROW(map.move_to(Vec3(std::nan(""), 0, 0)), Error);
}

TEST(OccupancyMap, ABandsProjectionMatchesItsCellsOnAShiftedRing) {
  // Cells set at random (occupied, free, left unknown) on a small box moved so that the ring
  // wraps in every axis; every column's projection over random bands against its cells one by one.
  OccupancyConfig c = dense_config();
  c.size_m = Vec3(3.0, 2.0, 1.5);
  Rng rng(4402);
  for (int trial = 0; trial < 6; ++trial) {
    OccupancyMap map(c);
    map.move_to(Vec3(0.37 * trial - 1.1, 0.53 * trial, 0.21 * trial + 0.4));
    const Cell lo = map.box_min();
    const Eigen::Vector3i n = map.dims();
    for (int x = 0; x < n.x(); ++x)
      for (int y = 0; y < n.y(); ++y)
        for (int z = 0; z < n.z(); ++z) {
          const int v = static_cast<int>(rng.below(6));
          if (v == 0) map.set(lo + Cell(x, y, z), Occupancy::kOccupied);
          if (v == 1 || v == 2) map.set(lo + Cell(x, y, z), Occupancy::kFree);
        }
    for (int b = 0; b < 8; ++b) {
      const auto z = [&] { return lo.z() - 3 + static_cast<int>(rng.below(static_cast<std::uint64_t>(n.z() + 6))); };
      int z0 = z(), z1 = z();
      if (b == 0) z0 = lo.z(), z1 = lo.z() + n.z() - 1;  // the whole height once
      std::vector<unsigned char> occupied, known;
      map.project_band(z0, z1, occupied, known);
      ASSERT_EQ(occupied.size(), static_cast<size_t>(n.x() * n.y()));
      for (int x = 0; x < n.x(); ++x)
        for (int y = 0; y < n.y(); ++y) {
          bool occ = false, kn = false;
          for (int zz = std::max(z0, lo.z()); zz <= std::min(z1, lo.z() + n.z() - 1); ++zz) {
            const Cell cell = lo + Cell(x, y, zz - lo.z());
            occ = occ || map.occupied(cell);
            kn = kn || map.log_odds(cell) != map.log_odds(lo - Cell(1, 1, 1));  // unknown: outside's value
          }
          const size_t k = static_cast<size_t>(x) * n.y() + y;
          EXPECT_EQ(occupied[k] != 0, occ) << x << " " << y << " [" << z0 << ", " << z1 << "]";
          EXPECT_EQ(known[k] != 0, kn) << x << " " << y;
        }
    }
  }
}

TEST(OccupancyMap, ABandsProjectionFollowsFusingAndMovingTheBox) {
  // The projection keeps its own bits per column: after random frames fused from random poses
  // and random moves of the box (cells forgotten), and on a box taller than one 64-bit word, every
  // column against its cells one by one.
  Rng rng(4411);
  for (const double height : {1.5, 7.3}) {
    OccupancyConfig c = dense_config();
    c.size_m = Vec3(3.0, 2.6, height);
    c.inflation_m = 0.2;
    OccupancyMap map(c);
    world::PinholeView v = small_view(13, 7);
    int occupied_columns = 0;
    for (int step = 0; step < 40; ++step) {
      const Vec3 at(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(0.5, 2.5));
      if (step % 3 == 0) map.move_to(at);
      v.origin = at;
      const double yaw = rng.uniform(-kPi, kPi), pitch = rng.uniform(-0.6, 0.6);
      const Mat3 R_wb = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY())).toRotationMatrix();
      v.R_wo = R_wb * small_view().R_wo;
      world::DepthImage img = flat(v, 0.0f);
      for (float& d : img.depth) {
        const auto kind = rng.below(10);
        d = kind == 0 ? std::nanf("") : kind == 1 ? world::DepthImage::kNoHit : static_cast<float>(rng.uniform(0.1, 3.0));
      }
      for (int f = 0, frames = step % 2 == 0 ? 7 : 1; f < frames; ++f) map.fuse(img, v);  // 6 hits: occupied
      if (step % 4 == 3) map.set(map.box_min() + Cell(1, 2, 3), Occupancy::kUnknown);
      const Cell lo = map.box_min();
      const Eigen::Vector3i n = map.dims();
      const int z0 = lo.z() + static_cast<int>(rng.below(static_cast<std::uint64_t>(n.z())));
      const int z1 = step % 5 == 0 ? lo.z() + n.z() - 1 : z0 + static_cast<int>(rng.below(20));
      std::vector<unsigned char> occupied, known;
      map.project_band(z0, z1, occupied, known);
      int wrong = 0;
      for (int x = 0; x < n.x(); ++x)
        for (int y = 0; y < n.y(); ++y) {
          bool occ = false, kn = false;
          for (int z = z0; z <= std::min(z1, lo.z() + n.z() - 1); ++z) {
            const Cell cell(lo.x() + x, lo.y() + y, z);
            occ = occ || map.occupied(cell);
            kn = kn || map.log_odds(cell) != OccupancyMap::kUnknownLogOdds;
          }
          const size_t k = static_cast<size_t>(x) * n.y() + y;
          wrong += (occupied[k] != 0) != occ || (known[k] != 0) != kn;
          occupied_columns += occ;
        }
      ASSERT_EQ(wrong, 0) << "height " << height << " step " << step;
    }
    EXPECT_GT(occupied_columns, 100) << "the frames marked little occupied: the test tests little";
  }
}

TEST(OccupancyMap, InflationGrowsOccupiedCellsByACubeOfVoxels) {
  OccupancyConfig cfg = dense_config();
  cfg.inflation_m = 0.2;  // two voxels
  OccupancyMap map(cfg);
  map.move_to(Vec3(0, 0, 1.5));
  const world::PinholeView v = small_view(1, 1);  // one ray, straight ahead
  for (int f = 0; f < 8; ++f) map.fuse(flat(v, 3.0f), v);
  const Cell end = map.cell_of(Vec3(3.05, 0.05, 1.55));
  ASSERT_TRUE(map.occupied(end));
  for (int dx = -3; dx <= 3; ++dx)
    for (int dy = -3; dy <= 3; ++dy)
      for (int dz = -3; dz <= 3; ++dz) {
        const Cell c = Cell(end + Cell(dx, dy, dz));
        const bool inside = std::abs(dx) <= 2 && std::abs(dy) <= 2 && std::abs(dz) <= 2;
        EXPECT_EQ(map.blocked(c), inside) << dx << " " << dy << " " << dz;
      }
  // The box moves so that the occupied cell leaves it and its neighbours stay: their inflation
  // leaves with it.
  {
    OccupancyMap moving(cfg);
    moving.move_to(Vec3(0, 0, 1.5));
    for (int f = 0; f < 8; ++f) moving.fuse(flat(v, 3.0f), v);
    ASSERT_TRUE(moving.blocked(Cell(end + Cell(1, 0, 0))));
    moving.move_to(moving.centre_of(Cell(end.x() + 1 + moving.dims().x() / 2, 0, end.z())));
    ASSERT_EQ(moving.box_min().x(), end.x() + 1);
    EXPECT_FALSE(moving.in_box(end));
    EXPECT_FALSE(moving.blocked(Cell(end + Cell(1, 0, 0))));
    EXPECT_FALSE(moving.blocked(Cell(end + Cell(2, 1, 0))));
  }
  // The obstacle goes: so does its inflation.
  for (int f = 0; f < 12; ++f) map.fuse(flat(v, world::DepthImage::kNoHit), v);
  EXPECT_FALSE(map.blocked(end));
  EXPECT_FALSE(map.blocked(Cell(end + Cell(0, 1, 0))));
}

TEST(OccupancyMap, ARayTouchesExactlyTheCellsItsSegmentPasses) {
  // One ray in a random direction from a random origin: the cells it updates are those a dense
  // sampling of its segment meets (brute force), and every one lies within half a cell's
  // diagonal of the segment.
  Rng rng(11);
  const double res = 0.1;
  for (int trial = 0; trial < 40; ++trial) {
    OccupancyMap map(dense_config());
    map.move_to(Vec3(0, 0, 1.5));
    world::PinholeView v = small_view(1, 1);
    v.origin = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.5, 3.0));
    const Vec3 z = Vec3(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 0.3)).normalized();
    const Vec3 x = z.unitOrthogonal(), y = z.cross(x);
    v.R_wo.col(0) = x, v.R_wo.col(1) = y, v.R_wo.col(2) = z;
    const float d = static_cast<float>(rng.uniform(0.5, 4.0));
    ASSERT_EQ(map.fuse(flat(v, d), v), 1);
    const Vec3 end = v.origin + d * z;
    std::set<std::array<int, 3>> sampled;
    for (int k = 0; k <= 20000; ++k) {
      const Cell c = map.cell_of(v.origin + (end - v.origin) * (k / 20000.0));
      if (map.in_box(c)) sampled.insert({c.x(), c.y(), c.z()});
    }
    int touched = 0;
    Cell c;
    const Cell lo = map.cell_of(v.origin).cwiseMin(map.cell_of(end)) - Cell::Ones();
    const Cell hi = map.cell_of(v.origin).cwiseMax(map.cell_of(end)) + Cell::Ones();
    for (c.x() = lo.x(); c.x() <= hi.x(); ++c.x())
      for (c.y() = lo.y(); c.y() <= hi.y(); ++c.y())
        for (c.z() = lo.z(); c.z() <= hi.z(); ++c.z()) {
          if (!map.in_box(c)) continue;  // the box ends 1 m below the flight height
          const bool updated = map.log_odds(c) != OccupancyMap::kUnknownLogOdds;
          const bool on_segment = sampled.count({c.x(), c.y(), c.z()}) > 0;
          if (on_segment) EXPECT_TRUE(updated) << trial << ": " << c.transpose();
          if (updated) {
            ++touched;
            const Vec3 q = map.centre_of(c), e = end - v.origin;
            const double t = std::clamp((q - v.origin).dot(e) / e.squaredNorm(), 0.0, 1.0);
            EXPECT_LE((v.origin + t * e - q).norm(), res * std::sqrt(3.0) / 2 + 1e-9) << trial;
          }
        }
    EXPECT_GE(touched, static_cast<int>(sampled.size()));
  }
}

TEST(OccupancyConfig, ReaderAndRangesNameTheKey) {
  EXPECT_EQ(read_occupancy_config(Config()).resolution_m, OccupancyConfig{}.resolution_m);
  const auto message = [](const std::string& yaml) {
    return saga::testing::error_message([&] { read_occupancy_config(Config::from_string(yaml, "t.yaml")); });
  };
  EXPECT_NE(message("map: {resolution_m: 0}").find("map.resolution_m"), std::string::npos);
  EXPECT_NE(message("map: {size_m: [20, 20]}").find("map.size_m"), std::string::npos);
  EXPECT_NE(message("map: {size_m: [1000, 1000, 100], resolution_m: 0.05}").find("cells"), std::string::npos);
  EXPECT_NE(message("map: {p_hit: 0.4}").find("p_hit"), std::string::npos);
  EXPECT_NE(message("map: {pixel_stride: 0}").find("map.pixel_stride"), std::string::npos);
  EXPECT_NE(message("map: {resoluton_m: 0.1}").find("unknown key"), std::string::npos);
}

}  // namespace
}  // namespace saga::mapping
