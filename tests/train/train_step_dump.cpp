// train_step_dump MODEL OUT_DIR: one training step's inputs and the C++ results, as .npy files,
// for the PyTorch twin of the training step to recompute (tests/train/train_twin_agreement.sh,
// perf/pytorch/check_train_agreement.py). In float64, so that the comparison checks the maths
// (the network in training mode, the trajectory cost, the loss and every parameter's gradient)
// rather than the order of float roundings. Two objectives, each in its folder:
//   default/  the paper's (configs/default.yaml's cost section)
//   extras/   with this project's options on: a virtual ceiling, the barrier, the ranking term
// Each holds depth, obs, velocity, acceleration, goal, R_wb, position, map_index (the batch),
// esdf_values_K, esdf_meta_K (origin x y z, resolution, nx ny nz) of the two maps, anchors
// (yaw, pitch, R_bp row-major per anchor), weights.yaml, loss (loss, traj, score, ranking),
// cost [B, N], and grad/NAME.npy for every parameter by its C++ name.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/model_file.hpp"
#include "saga/train/cost.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/npy.hpp"

namespace {

using namespace saga;
using saga::testing::write_npy;

void dump_case(model::PlannerNet& net, const std::string& out, const train::CostWeights& w) {
  namespace fs = std::filesystem;
  fs::create_directories(out + "/grad");
  const model::ModelConfig& mc = net->config();
  std::vector<world::GeometricWorld> worlds;
  std::vector<world::EsdfGrid> grids;
  for (std::uint64_t seed : {11, 12}) {
    world::PillarsConfig pc;
    pc.x_min = -10, pc.x_max = 10, pc.y_min = -10, pc.y_max = 10, pc.start_x = -8, pc.goal_x = 8;
    pc.start_goal_y_range = 2;
    pc.density_per_m2 = 0.12;
    worlds.emplace_back(world::generate_pillars(pc, seed));
    world::EsdfConfig ec;
    ec.resolution_m = 0.2;
    grids.push_back(world::EsdfGrid::build(worlds.back(), ec));
  }
  const int B = 8;
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  auto depth = torch::empty({B, 1, mc.input_height, mc.input_width}, torch::kFloat32);
  auto obs = torch::empty({B, 9}, f64);
  train::CostInputs in;
  in.velocity = torch::empty({B, 3}, f64);
  in.acceleration = torch::empty({B, 3}, f64);
  in.goal = torch::empty({B, 3}, f64);
  in.position = torch::empty({B, 3}, f64);
  in.R_wb = torch::empty({B, 3, 3}, f64);
  in.map_index = torch::empty({B}, torch::kInt64);
  Rng rng(31);
  const world::DepthCamera camera;
  for (int b = 0; b < B; ++b) {
    const int m = b % 2;
    Pose p;
    do {
      p.position = Vec3(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(1, 3));
    } while (worlds[static_cast<size_t>(m)].distance(p.position) < 0.5);
    p.yaw_rad = rng.uniform(-3, 3);
    p.pitch_rad = rng.normal(0, 0.15);
    p.roll_rad = rng.normal(0, 0.15);
    const world::DepthImage d = camera.render(worlds[static_cast<size_t>(m)], p);
    model::depth_into_tensor(d.depth.data(), d.width, d.height, mc.max_depth_m, depth[b].data_ptr<float>());
    const Vec3 v(rng.uniform(0, 5), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 a(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1));
    const Vec3 g(rng.uniform(2, 12), rng.uniform(-4, 4), rng.uniform(-1, 1));
    const Observation o = normalize_observation(v, a, g, mc.limits, mc.goal_scale_m);
    const Mat3 R = world_from_body(p);
    for (int j = 0; j < 3; ++j) {
      in.velocity[b][j] = v(j);
      in.acceleration[b][j] = a(j);
      in.goal[b][j] = g(j);
      in.position[b][j] = p.position(j);
      for (int i = 0; i < 3; ++i) in.R_wb[b][j][i] = R(j, i);
    }
    for (int j = 0; j < 9; ++j) obs[b][j] = o(j);
    in.map_index[b] = m;
  }
  const auto depth64 = depth.to(torch::kFloat64);
  const train::EsdfBank bank(grids);
  net->train();
  net->zero_grad();
  const model::NetOutput outp = net->forward(depth64, obs);
  const train::LossTerms l = train::planner_loss(outp.u, outp.score, in, bank, mc.lattice, mc.limits, w);
  l.loss.backward();

  write_npy(out + "/depth.npy", depth64);
  write_npy(out + "/obs.npy", obs);
  write_npy(out + "/velocity.npy", in.velocity);
  write_npy(out + "/acceleration.npy", in.acceleration);
  write_npy(out + "/goal.npy", in.goal);
  write_npy(out + "/R_wb.npy", in.R_wb);
  write_npy(out + "/position.npy", in.position);
  write_npy(out + "/map_index.npy", in.map_index);
  for (size_t k = 0; k < grids.size(); ++k) {
    const auto& g = grids[k];
    write_npy(out + "/esdf_values_" + std::to_string(k) + ".npy",
              torch::from_blob(const_cast<float*>(g.data().data()), {static_cast<int64_t>(g.data().size())}, torch::kFloat32));
    write_npy(out + "/esdf_meta_" + std::to_string(k) + ".npy",
              torch::tensor({g.origin().x(), g.origin().y(), g.origin().z(), g.resolution(), double(g.dims().x()),
                             double(g.dims().y()), double(g.dims().z())}, f64));
  }
  const AnchorLattice lattice(mc.lattice);
  auto anchors = torch::empty({lattice.size(), 11}, f64);
  for (int i = 0; i < lattice.size(); ++i) {
    anchors[i][0] = lattice.anchor(i).yaw_rad;
    anchors[i][1] = lattice.anchor(i).pitch_rad;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) anchors[i][2 + 3 * r + c] = lattice.anchor(i).R_bp(r, c);
  }
  write_npy(out + "/anchors.npy", anchors);
  write_npy(out + "/loss.npy", torch::stack({l.loss, l.traj, l.score, l.ranking}).to(torch::kFloat64));
  write_npy(out + "/cost.npy", l.cost);
  for (const auto& p : net->named_parameters())
    if (p.value().grad().defined()) write_npy(out + "/grad/" + p.key() + ".npy", p.value().grad());
  std::ofstream y(out + "/weights.yaml");
  y.precision(17);
  y << "smoothness: " << w.smoothness << "\nacceleration: " << w.acceleration << "\nsafety: " << w.safety
    << "\ngoal: " << w.goal << "\ngoal_lateral: " << w.goal_lateral << "\nsafety_d0_m: " << w.safety_d0_m
    << "\nsafety_sigma_m: " << w.safety_sigma_m << "\nceiling_m: " << w.ceiling_m
    << "\nsafety_samples: " << w.safety_samples << "\nbarrier: " << w.barrier << "\nbarrier_m: " << w.barrier_m
    << "\ntraj: " << w.traj << "\nscore: " << w.score << "\nscore_ranking: " << w.score_ranking
    << "\nranking_temperature: " << w.ranking_temperature << "\nhorizon_s: " << horizon_s(mc.lattice, mc.limits)
    << "\nradius_m: " << mc.lattice.radius_m << "\nrefine_yaw_deg: " << mc.lattice.refine_yaw_deg
    << "\nrefine_pitch_deg: " << mc.lattice.refine_pitch_deg << "\nmax_speed_mps: " << mc.limits.max_speed_mps
    << "\nmax_accel_mps2: " << mc.limits.max_accel_mps2 << "\n";
  if (!y) throw Error("cannot write " + out + "/weights.yaml");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: train_step_dump MODEL OUT_DIR\n");
    return 2;
  }
  try {
    torch::set_num_threads(1);
    model::LoadedModel m = model::load_model(argv[1]);
    m.net->to(torch::kFloat64);
    train::CostWeights paper;
    dump_case(m.net, std::string(argv[2]) + "/default", paper);
    train::CostWeights extras;
    extras.ceiling_m = 3.5;
    extras.barrier = 10.0;
    extras.score_ranking = 0.5;
    dump_case(m.net, std::string(argv[2]) + "/extras", extras);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_step_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
