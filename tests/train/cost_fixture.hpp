#pragma once
// Seeded batches for the cost tests: two small pillar maps' ESDFs, random rolled and pitched
// poses, states and goals, and random decoder outputs.
#include <torch/torch.h>

#include <vector>

#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/train/cost.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::train::testing {

struct Fixture {
  std::vector<world::EsdfGrid> grids;
  std::vector<Pose> poses;
  std::vector<Vec3> v0, a0, goal;
  std::vector<int> map;
  torch::Tensor u;  // [B, 15, 9] double

  explicit Fixture(int B) {
    for (std::uint64_t seed : {1, 2}) {
      world::PillarsConfig pc;
      pc.x_min = -10, pc.x_max = 10, pc.y_min = -10, pc.y_max = 10, pc.start_x = -8, pc.goal_x = 8;
      pc.start_goal_y_range = 2;
      world::EsdfConfig ec;
      ec.resolution_m = 0.2;
      grids.push_back(world::EsdfGrid::build(world::GeometricWorld(world::generate_pillars(pc, seed)), ec));
    }
    Rng rng(3);
    for (int b = 0; b < B; ++b) {
      Pose p;
      p.position = Vec3(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(1, 3));
      p.yaw_rad = rng.uniform(-3, 3);
      p.pitch_rad = rng.normal(0, 0.15);
      p.roll_rad = rng.normal(0, 0.15);
      poses.push_back(p);
      v0.push_back(Vec3(rng.uniform(0, 5), rng.uniform(-1, 1), rng.uniform(-1, 1)));
      a0.push_back(Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)));
      goal.push_back(Vec3(rng.uniform(2, 12), rng.uniform(-4, 4), rng.uniform(-1, 1)));
      map.push_back(b % 2);
    }
    u = torch::rand({B, 15, 9}, torch::kFloat64) * 1.8 - 0.9;
  }

  CostInputs inputs() const {
    const int B = static_cast<int>(poses.size());
    CostInputs in;
    in.velocity = torch::empty({B, 3}, torch::kFloat64);
    in.acceleration = torch::empty({B, 3}, torch::kFloat64);
    in.goal = torch::empty({B, 3}, torch::kFloat64);
    in.position = torch::empty({B, 3}, torch::kFloat64);
    in.R_wb = torch::empty({B, 3, 3}, torch::kFloat64);
    in.map_index = torch::empty({B}, torch::kInt64);
    for (int b = 0; b < B; ++b) {
      const Mat3 R = world_from_body(poses[b]);
      for (int j = 0; j < 3; ++j) {
        in.velocity[b][j] = v0[b](j);
        in.acceleration[b][j] = a0[b](j);
        in.goal[b][j] = goal[b](j);
        in.position[b][j] = poses[b].position(j);
        for (int i = 0; i < 3; ++i) in.R_wb[b][j][i] = R(j, i);
      }
      in.map_index[b] = map[b];
    }
    return in;
  }
};

}  // namespace saga::train::testing
