// saga demo: fly a planner through one seeded pillar map (the shipped SAGA model; Ego-planner in a
// build without LibTorch), draw the flight, and write the map and the depth image at its start.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/bench/replay.hpp"
#include "saga/core/error.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/sim/simulator.hpp"
#include "saga/sim/episode.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/image_io.hpp"
#include "saga/world/map_io.hpp"

namespace saga::cli {

namespace {

struct FlyArgs {
#ifdef SAGA_WITH_TORCH
  std::string model;    // a model file; "" and no --planner: saga, found as saga eval finds model names
  std::string planner;  // a planner name as saga eval takes (default: the --model file)
#else
  std::string model;    // no network without LibTorch
  std::string planner = "ego-planner";
#endif
  std::uint64_t seed = 7;
  double speed = 4.0;
  std::string out_dir = "out/demo";
  bool ideal = false;
  bool check = false;  // fly through the depth check (section check) whatever check.enabled says
  std::string trace;  // CSV of the flight's trace ("" = none)
  std::string replay;  // the flight's 3D replay page ("" = none)
  ConfigOptions config;
};

// One row per control tick; clearance is the true distance to the nearest obstacle (ground included;
// the metrics' Avg./Min. Safety leave the ground out).
void write_trace(const std::string& path, const sim::EpisodeResult& r, const world::World& world) {
  std::ostringstream os;
  os << std::setprecision(9)
     << "t_s,x,y,z,vx,vy,vz,cmd_x,cmd_y,cmd_z,cmd_vx,cmd_vy,cmd_vz,yaw_rad,clearance_m,plan,anchor,latency_ms\n";
  for (const auto& p : r.trace) {
    os << p.t;
    for (const Vec3* v : {&p.position, &p.velocity, &p.command_position, &p.command_velocity})
      os << ',' << v->x() << ',' << v->y() << ',' << v->z();
    // plan: where a new plan at this tick came from ("" when none); anchor: its lattice token or -1.
    os << ',' << p.yaw_rad << ',' << world.distance(p.position) << ',' << (p.planned ? plan::to_string(p.source) : "")
       << ',' << p.chosen_anchor << ',' << p.planning_latency_ms << '\n';
  }
  write_file_atomically(path, os.str());
}

// The q-quantile of `v` (nearest rank; NaN when empty).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

// For a planner that reports its parts: the replans' latency and the map fusion per frame.
std::string parts_line(const std::vector<double>& replan_ms, const std::vector<double>& search_ms,
                       const std::vector<double>& optimise_ms, const std::vector<double>& map_ms) {
  if (replan_ms.empty() && map_ms.empty()) return "";
  std::ostringstream os;
  os << std::setprecision(3) << "\n  replans        " << replan_ms.size() << ", median " << quantile(replan_ms, 0.5)
     << " ms, p95 " << quantile(replan_ms, 0.95) << " ms (map fusion included); search median "
     << quantile(search_ms, 0.5) << " ms, optimisation median " << quantile(optimise_ms, 0.5) << " ms"
     << "\n  map fusion     median " << quantile(map_ms, 0.5) << " ms, p95 " << quantile(map_ms, 0.95) << " ms a frame";
  return os.str();
}

void run_fly(const FlyArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const Config config = load_config(a.config);
  // As saga eval flies NAME (or NAME+check with --check): the paper's selection or the depth check,
  // then the shared stop at the goal.
  plan::FlightStackConfig stack = plan::read_flight_stack_config(config);  // models found as saga eval finds them
  plan::PlannerSpec name;
  if (a.planner.empty()) {
    name.base = a.model.empty() ? "saga" : a.model;
  } else {
    name = plan::PlannerSpec::parse(a.planner);
  }
  name.check = name.check || a.check;
  const world::MapSpec spec = world::generate_map("pillars", config, a.seed);
  const world::GeometricWorld world(spec);
  const sim::Simulator simulator(config);
  sim::EpisodeConfig ec = simulator.episode_at(a.speed);
  stack.guide.fence_to_region(sim::flight_region(spec, ec));  // as saga eval
  auto planner = plan::wrap_flight_stack(plan::make_base_planner(name, stack, a.speed), name.check, stack, a.speed, name.guide);
  if (a.ideal) ec.ideal_tracking = true;
  std::vector<std::vector<Vec3>> fans;
  int plan_count = 0;
  std::vector<double> replan_ms, search_ms, optimise_ms, map_ms;  // the classical planners' parts
  if (!a.replay.empty() && !bench::replay_available()) bench::replay_html("");  // says why, before the flight
  bench::ReplayOptions replay_options;
  replay_options.depth_range_m = simulator.config().camera.max_range_m;
  bench::ReplayRecorder recorder(replay_options);
  const sim::PlanObserver record = recorder.observer();
  const auto observer = [&](const sim::PlanEvent& e) {
    if (!a.replay.empty()) record(e);
    const plan::PlanResult& r = e.result;
    if (r.parts.map_ms > 0) map_ms.push_back(r.parts.map_ms);
    if (r.best().source == plan::PlanSource::kSpline) {
      replan_ms.push_back(r.latency_ms);
      search_ms.push_back(r.parts.search_ms);
      optimise_ms.push_back(r.parts.optimise_ms);
    }
    if (plan_count++ % 20 != 0) return;  // a fan every ~0.7 s
    for (const auto& c : r.candidates) {
      if (c.source == plan::PlanSource::kKeep) continue;  // the path flown on is no new candidate
      std::vector<Vec3> line;
      for (int k = 0; k <= 10; ++k) line.push_back(e.origin + e.R_wb * c.trajectory.position(c.trajectory.duration() * k / 10));
      fans.push_back(line);
    }
  };
  const sim::EpisodeResult r = simulator.fly(world, *planner, ec, observer);
  std::filesystem::create_directories(a.out_dir);
  world::TopViewOptions opt;
  opt.fans = fans;
  for (const auto& p : r.trace) {
    opt.speed_path.push_back(p.position);
    opt.speeds.push_back(p.velocity.norm());
  }
  opt.max_speed = a.speed * 1.2;
  const std::string png = a.out_dir + "/demo.png";
  world::write_top_view(spec, png, opt);
  // The map and what the camera sees at the start, facing the goal (saga map and saga render
  // make the same for any map and pose).
  const std::string dir = a.out_dir + "/";
  world::save_map(spec, dir + "map.yaml");
  const world::DepthCamera camera(world::read_camera(config));
  const world::DepthImage start_depth = camera.render(world, start_pose(spec));
  world::write_depth_png_mm(start_depth, dir + "depth.png");
  world::write_depth_preview(start_depth, camera.config().max_range_m, dir + "depth_preview.png");
  if (!a.trace.empty()) write_trace(a.trace, r, world);
  if (!a.replay.empty()) {
    bench::ReplayInfo info;
    info.planner = planner->name();
    info.speed_mps = a.speed;
    info.map_seed = a.seed;
    info.goal_radius_m = ec.goal_radius_m;
    std::ostringstream title;
    title << info.planner << " at " << a.speed << " m/s, pillar map seed " << a.seed;
    info.title = title.str();
    bench::write_replay(a.replay, bench::replay_json(recorder, spec, world, r, info));
  }
  const auto& m = r.metrics;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "saga demo: " << planner->name() << " at " << a.speed << " m/s through pillar map seed " << a.seed
            << " (" << spec.obstacles.size() << " pillars), " << (ec.ideal_tracking ? "ideal tracking" : "SO3 controller")
            << "\n  outcome        " << sim::to_string(r.outcome) << " after " << r.end_time_s << " s"
            << "\n  path length    " << m.length_m << " m"
            << "\n  avg safety     " << m.avg_clearance_m << " m"
            << "\n  min safety     " << m.min_clearance_m << " m"
            << "\n  smoothness     " << m.smoothness << " m^2/s^5"
            << "\n  max speed      " << m.max_speed_mps << " m/s"
            << "\n  planning       " << r.plans << " plans, mean " << m.mean_latency_ms << " ms" << parts_line(replan_ms, search_ms, optimise_ms, map_ms)
            << "\n  picture        " << png << (a.trace.empty() ? "" : "\n  trace          " + a.trace)
            << (a.replay.empty() ? "" : "\n  replay         " + a.replay)
            << "\n  map, depth     " << dir << "map.yaml, " << dir << "depth.png (16-bit, mm), " << dir << "depth_preview.png"
            << "\n  done in " << wall << " s\n";
}

}  // namespace

void register_demo(CLI::App& app) {
  auto a = std::make_shared<FlyArgs>();
#ifdef SAGA_WITH_TORCH
  auto* cmd = app.add_subcommand("demo", "fly the shipped SAGA model through a seeded pillar map and draw the flight");
  cmd->add_option("--model", a->model, "model file (default: saga.pt of the models folder saga eval uses: $SAGA_MODELS_DIR, ./models, or the models saga was built or installed with)");
#else
  auto* cmd = app.add_subcommand("demo", "fly Ego-planner through a seeded pillar map and draw the flight (this build has no LibTorch)");
#endif
  cmd->add_option("--planner", a->planner, "a planner name as saga eval takes (saga, yopo+check, ego-planner...) instead of --model");
  cmd->add_option("--seed", a->seed, "map seed")->capture_default_str()->check(seed_check());
  cmd->add_option("--speed", a->speed, "maximum speed (m/s)")->capture_default_str()->check(CLI::Range(plan::kMinFlightSpeedMps, plan::kMaxFlightSpeedMps));
  cmd->add_option("--out", a->out_dir, "output folder")->capture_default_str();
  cmd->add_flag("--ideal", a->ideal, "follow the reference exactly instead of flying the quadrotor model");
  cmd->add_flag("--check", a->check, "choose through the depth check (section check), as saga eval NAME+check");
  cmd->add_option("--trace", a->trace, "also write the flight's trace as CSV (one row per control tick)");
  cmd->add_option("--replay", a->replay, "also write the flight's 3D replay page (one self-contained HTML file)");
  add_config_options(*cmd, a->config);
  cmd->callback([a]() { run_fly(*a); });
}

}  // namespace saga::cli
