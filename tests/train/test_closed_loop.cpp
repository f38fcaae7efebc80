// Closed-loop training: the states' files, a run that mixes flown states in (reproducible,
// resumed without flying again, unchanged when the share is 0), and the flights themselves (the
// network's view of where it flew, the depth rendered there).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/model/model_file.hpp"
#include "saga/plan/planner.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/closed_loop_flights.hpp"
#include "saga/train/trainer.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/temp_dir.hpp"
#include "support/tiny_bank.hpp"
#include "support/weights.hpp"

namespace saga::train {
namespace {

namespace fs = std::filesystem;
using saga::testing::weights_of;

using saga::testing::small_maps;
// The bank folder is made once per process (temp_dir without create clears its path).
BankConfig tiny_bank() {
  static const BankConfig bank = saga::testing::tiny_bank("cl_bank");
  return bank;
}

ClosedLoopRound synthetic_round(int epoch, const std::vector<world::MapSpec>& maps, int per_map) {
  ClosedLoopRound r;
  r.epoch = epoch;
  const world::CameraConfig cam;
  r.width = cam.intrinsics.width;
  r.height = cam.intrinsics.height;
  const world::DepthCamera camera(cam);
  Rng rng(derive_seed(77, static_cast<std::uint64_t>(epoch)));
  for (int m = 0; m < static_cast<int>(maps.size()); ++m) {
    const world::GeometricWorld world(maps[static_cast<size_t>(m)]);
    for (int k = 0; k < per_map; ++k) {
      FlownState s;
      s.map = m;
      s.pose.position = maps[static_cast<size_t>(m)].start + Vec3(rng.uniform(0, 3), rng.uniform(-1, 1), 0);
      s.pose.yaw_rad = rng.uniform(-0.5, 0.5);
      s.motion.velocity_body = Vec3(rng.uniform(0, 5), rng.uniform(-1, 1), 0);
      s.motion.accel_body = Vec3(rng.uniform(-2, 2), 0, 0);
      s.motion.goal_body = Vec3(10, rng.uniform(-3, 3), 0);
      const world::DepthImage d = camera.render(world, s.pose);
      for (float v : d.depth) s.depth_mm.push_back(world::DepthImage::is_hit(v) ? static_cast<std::uint16_t>(std::lround(v * 1000)) : 0);
      r.states.push_back(std::move(s));
    }
  }
  r.by_speed.push_back({2.0, static_cast<int>(maps.size()), 1, 0});
  return r;
}

TEST(ClosedLoop, RoundFilesRoundTripAndRefuseDamage) {
  const std::string dir = saga::testing::temp_dir("cl_files");
  std::vector<world::MapSpec> maps{make_map(small_maps(), plan_map(small_maps(), 0))};
  ClosedLoopRound r = synthetic_round(3, maps, 4);
  r.maps = {5};
  save_round(r, dir + "/a.states");
  const ClosedLoopRound back = load_round(dir + "/a.states");
  EXPECT_EQ(back.epoch, 3);
  EXPECT_EQ(back.maps, r.maps);
  ASSERT_EQ(back.states.size(), r.states.size());
  for (size_t i = 0; i < r.states.size(); ++i) {
    EXPECT_EQ(back.states[i].pose.position, r.states[i].pose.position);
    EXPECT_EQ(back.states[i].pose.yaw_rad, r.states[i].pose.yaw_rad);
    EXPECT_EQ(back.states[i].motion.goal_body, r.states[i].motion.goal_body);
    EXPECT_EQ(back.states[i].depth_mm, r.states[i].depth_mm);
  }
  ASSERT_EQ(back.by_speed.size(), 1u);
  EXPECT_EQ(back.by_speed[0].successes, 1);
  // Truncated, foreign, a NaN inside, a map index out of range: refused by name.
  std::string bytes;
  {
    std::ifstream in(dir + "/a.states", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir + "/" + name, std::ios::binary) << b;
    return dir + "/" + name;
  };
  EXPECT_THROW(load_round(write("short.states", bytes.substr(0, bytes.size() - 7))), Error);
  EXPECT_THROW(load_round(write("foreign.states", "PNG" + bytes)), Error);
  EXPECT_THROW(load_round(write("longer.states", bytes + "x")), Error);
  EXPECT_THROW(load_round(dir + "/missing.states"), Error);
  ClosedLoopRound bad = r;
  bad.states[1].motion.velocity_body.x() = std::nan("");
  save_round(bad, dir + "/nan.states");
  try {
    load_round(dir + "/nan.states");
    ADD_FAILURE() << "a NaN state was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
  bad = r;
  bad.states[0].depth_mm.pop_back();
  EXPECT_THROW(save_round(bad, dir + "/size.states"), Error);
}

TrainJob loop_job(const std::string& run, double share, int* flown) {
  TrainJob job = saga::testing::tiny_bank_job(tiny_bank(), run, 3);
  job.closed_loop.share = share;
  job.closed_loop.first_epoch = 1;
  job.closed_loop.maps = 2;
  job.closed_loop.rounds_kept = 1;
  job.collect = [flown](model::PlannerNet&, int epoch, const std::vector<world::MapSpec>& maps) {
    ++*flown;
    return synthetic_round(epoch, maps, 5);
  };
  return job;
}

TEST(ClosedLoop, TrainingMixesFlownStatesReproduciblyAndResumesWithoutFlyingAgain) {
  const std::string a = saga::testing::temp_dir("cl_a", false), b = saga::testing::temp_dir("cl_b", false),
                    c = saga::testing::temp_dir("cl_c", false), plain = saga::testing::temp_dir("cl_plain", false),
                    zero = saga::testing::temp_dir("cl_zero", false);
  int flown = 0;
  train(loop_job(a, 0.5, &flown));
  EXPECT_EQ(flown, 2) << "a round before epochs 1 and 2";
  EXPECT_TRUE(fs::exists(a + "/closed-loop/epoch-001.states"));
  EXPECT_TRUE(fs::exists(a + "/closed-loop/epoch-002.states"));
  {
    std::ifstream csv(a + "/closed-loop/rounds.csv");
    std::string header, row;
    std::getline(csv, header);
    EXPECT_EQ(header, "epoch,speed,flights,successes,collisions,states");
    int rows = 0;
    while (std::getline(csv, row)) ++rows;
    EXPECT_EQ(rows, 2);
  }
  flown = 0;
  train(loop_job(b, 0.5, &flown));
  const auto wa = weights_of(a + "/model.pt"), wb = weights_of(b + "/model.pt");
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wb[i])) << "same seed, same weights";

  // Interrupted inside epoch 2 (after the round before it was flown), resumed: only the rounds
  // not yet on disk are flown, and the weights are the uninterrupted run's.
  struct Interrupt {};
  flown = 0;
  EXPECT_THROW(train(loop_job(c, 0.5, &flown), [](const TrainProgress& p) {
                 if (p.step == 9) throw Interrupt{};
               }),
               Interrupt);
  EXPECT_EQ(flown, 1);
  flown = 0;
  TrainJob resume = loop_job(c, 0.5, &flown);
  resume.resume = true;
  train(resume);
  EXPECT_EQ(flown, 1) << "epoch 1's round read from its file, epoch 2's flown";
  const auto wc = weights_of(c + "/model.pt");
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wc[i])) << "parameter " << i;
  // A missing round file cannot be flown again with the right weights: named, not papered over.
  fs::remove(c + "/closed-loop/epoch-001.states");
  fs::remove(c + "/closed-loop/epoch-002.states");
  {
    TrainJob again = loop_job(c, 0.5, &flown);
    again.resume = true;
    again.train.epochs = 4;
    EXPECT_THROW(train(again), Error);
  }

  // The mixed states change the training; off, it is the run without closed loop bit for bit.
  flown = 0;
  TrainJob none = loop_job(plain, 0.5, &flown);
  none.closed_loop = {};
  none.collect = {};
  train(none);
  train(loop_job(zero, 0.0, &flown));
  EXPECT_EQ(flown, 0);
  const auto wp = weights_of(plain + "/model.pt"), wz = weights_of(zero + "/model.pt");
  bool differs = false;
  for (size_t i = 0; i < wp.size(); ++i) {
    ASSERT_TRUE(torch::equal(wp[i], wz[i])) << "share 0 is no closed loop";
    differs = differs || !torch::equal(wp[i], wa[i]);
  }
  EXPECT_TRUE(differs) << "the flown states reached the batches";
  // Closed loop needs the bank, and flights to collect.
  TrainJob on_data = loop_job(saga::testing::temp_dir("cl_d", false), 0.5, &flown);
  on_data.data_dir = saga::testing::temp_dir("cl_dataset");
  try {
    train(on_data);
    ADD_FAILURE() << "closed loop on a dataset";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("train without --data"), std::string::npos) << e.what();
  }
  TrainJob no_flights = loop_job(saga::testing::temp_dir("cl_e", false), 0.5, &flown);
  no_flights.collect = {};
  EXPECT_THROW(train(no_flights), Error);
}

TEST(ClosedLoopFlights, StatesAreTheNetworksViewOfWhereItFlewWithTheirDepthRenderedThere) {
  ClosedLoopFlights f = read_closed_loop_flights(Config());
  f.loop.speeds = {2.0, 4.0};
  f.loop.keep_every = 5;
  f.loop.threads = 2;
  f.goal_length_m = 6.0;
  const DatasetConfig geometry = small_maps();
  std::vector<world::MapSpec> maps{make_map(geometry, plan_map(geometry, 0)), make_map(geometry, plan_map(geometry, 1))};
  model::ModelConfig mc;
  mc.seed = 3;
  model::PlannerNet net = model::make_network(mc);
  const ClosedLoopCollector collect = make_closed_loop_collector(f);
  const ClosedLoopRound r = collect(net, 2, maps);
  EXPECT_EQ(r.epoch, 2);
  ASSERT_EQ(r.by_speed.size(), 2u);
  for (const auto& s : r.by_speed) EXPECT_EQ(s.flights, 2);
  ASSERT_FALSE(r.states.empty());
  const world::DepthCamera camera(f.simulator.config().camera);
  std::vector<int> per_map(2, 0);
  for (const FlownState& s : r.states) {
    ASSERT_GE(s.map, 0);
    ASSERT_LT(s.map, 2);
    ++per_map[static_cast<size_t>(s.map)];
    const world::MapSpec& spec = maps[static_cast<size_t>(s.map)];
    EXPECT_GE(s.pose.position.x(), spec.bounds.min.x());
    EXPECT_LE(s.pose.position.x(), spec.bounds.max.x());
    EXPECT_LE(s.motion.goal_body.norm(), f.goal_length_m + 1e-9);
    // At 4 m/s the state is scaled to the training speed, so neither speed exceeds the limits by much.
    EXPECT_LT(s.motion.velocity_body.norm(), 1.5 * mc.limits.max_speed_mps);
    world::MapSpec flown = spec;
    if (s.map % 2 == 1) std::swap(flown.start, flown.goal);
    const world::DepthImage d = camera.render(world::GeometricWorld(flown), s.pose);
    ASSERT_EQ(d.depth.size(), s.depth_mm.size());
    for (size_t i = 0; i < d.depth.size(); i += 97)
      EXPECT_EQ(s.depth_mm[i], world::DepthImage::is_hit(d.depth[i])
                                   ? static_cast<std::uint16_t>(std::clamp(std::lround(d.depth[i] * 1000.0), 1L, 65535L))
                                   : 0);
  }
  EXPECT_GT(per_map[0], 0);
  EXPECT_GT(per_map[1], 0);
  // The first state of map 1 is at its goal end (flown the other way), with the goal ahead of it.
  for (const FlownState& s : r.states)
    if (s.map == 1) {
      EXPECT_LT((s.pose.position - maps[1].goal).norm(), 0.5);
      break;
    }
  // The same weights fly the same round.
  const ClosedLoopRound again = collect(net, 2, maps);
  ASSERT_EQ(again.states.size(), r.states.size());
  for (size_t i = 0; i < r.states.size(); ++i) {
    EXPECT_EQ(again.states[i].pose.position, r.states[i].pose.position);
    EXPECT_EQ(again.states[i].motion.velocity_body, r.states[i].motion.velocity_body);
  }
}

}  // namespace
}  // namespace saga::train
