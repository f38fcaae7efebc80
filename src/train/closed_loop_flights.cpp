#include "saga/train/closed_loop_flights.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/parallel.hpp"
#include "saga/plan/learned/learned_planner.hpp"
#include "saga/plan/speed_scale.hpp"
#include "saga/sim/recorder.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"

namespace saga::train {

ClosedLoopFlights read_closed_loop_flights(const Config& config) {
  ClosedLoopFlights f;
  f.loop = read_closed_loop_config(config);
  f.simulator = sim::Simulator(config);
  f.stack = plan::read_flight_stack_config(config);
  f.goal_length_m = read_augment_config(config).goal_length_m;
  for (double v : f.loop.speeds) f.simulator.episode_at(v);  // every speed refused by name before a flight
  return f;
}

namespace {

struct Flight {
  int map;
  double speed;
};

// The depth as a dataset stores it: millimetres, 0 for no return.
std::vector<std::uint16_t> to_millimetres(const world::DepthImage& d) {
  std::vector<std::uint16_t> mm(d.depth.size());
  std::transform(d.depth.begin(), d.depth.end(), mm.begin(), world::depth_to_millimetres);
  return mm;
}

}  // namespace

ClosedLoopCollector make_closed_loop_collector(const ClosedLoopFlights& config) {
  return [config](model::PlannerNet& net, int epoch, const std::vector<world::MapSpec>& maps) {
    ClosedLoopRound round;
    round.epoch = epoch;
    round.width = config.simulator.config().camera.intrinsics.width;
    round.height = config.simulator.config().camera.intrinsics.height;
    const MotionLimits& trained = net->config().limits;
    std::vector<Flight> flights;
    for (int m = 0; m < static_cast<int>(maps.size()); ++m)
      for (double v : config.loop.speeds) flights.push_back({m, v});
    // One planner a flight, each a snapshot of the weights, made here, on one thread.
    net->eval();
    std::vector<std::unique_ptr<plan::Planner>> planners;
    std::vector<std::vector<sim::PlannedState>> asked(flights.size());
    for (std::size_t i = 0; i < flights.size(); ++i) {
      plan::LearnedPlannerOptions o;
      o.speed_mps = flights[i].speed;
      o.threads = 1;
      auto recorder = std::make_unique<sim::RecordingPlanner>(std::make_unique<plan::LearnedPlanner>(net, o),
                                                              config.loop.keep_every, &asked[i]);
      planners.push_back(plan::wrap_flight_stack(std::move(recorder), /*check=*/false, config.stack, flights[i].speed));
    }
    std::vector<sim::EpisodeOutcome> outcome(flights.size());
    std::vector<std::vector<FlownState>> kept(flights.size());
    const world::DepthCamera camera(config.simulator.config().camera);
    parallel_for(static_cast<int>(flights.size()), config.loop.threads, [&](int i, int) {
      const Flight& f = flights[static_cast<std::size_t>(i)];
      world::MapSpec spec = maps[static_cast<std::size_t>(f.map)];
      if (f.map % 2 == 1) std::swap(spec.start, spec.goal);  // every other map flown the other way
      const world::GeometricWorld world(spec);
      const sim::EpisodeResult res = config.simulator.fly(world, *planners[static_cast<std::size_t>(i)], f.speed);
      outcome[static_cast<std::size_t>(i)] = res.outcome;
      // The network's view: the state at the training speed, the goal at most goal_length_m away.
      const double r = plan::SpeedScale::of(trained, f.speed).ratio;
      for (const sim::PlannedState& p : asked[static_cast<std::size_t>(i)]) {
        const Vec3& x = p.position_world;
        if (x.x() < spec.bounds.min.x() || x.x() > spec.bounds.max.x() || x.y() < spec.bounds.min.y() ||
            x.y() > spec.bounds.max.y())
          continue;  // outside the map's ESDF
        FlownState s;
        s.map = f.map;
        s.pose = pose_of(x, p.R_wb);
        s.motion.velocity_body = p.velocity_body / r;
        s.motion.accel_body = p.accel_body / (r * r);
        const double g = p.goal_body.norm();
        s.motion.goal_body = g > config.goal_length_m ? Vec3(p.goal_body * (config.goal_length_m / g)) : p.goal_body;
        // Rendered again at the state's pose (the frame in flight came from the vehicle's own pose,
        // the plan from the reference state: J and the depth must see the same place).
        s.depth_mm = to_millimetres(camera.render(world, s.pose));
        kept[static_cast<std::size_t>(i)].push_back(std::move(s));
      }
    });
    round.maps.clear();
    for (double v : config.loop.speeds) {
      ClosedLoopRound::Flights by;
      by.speed = v;
      for (std::size_t i = 0; i < flights.size(); ++i) {
        if (flights[i].speed != v) continue;
        ++by.flights;
        by.successes += outcome[i] == sim::EpisodeOutcome::kSuccess;
        by.collisions += outcome[i] == sim::EpisodeOutcome::kCollision;
      }
      round.by_speed.push_back(by);
    }
    for (auto& k : kept)
      for (auto& s : k) round.states.push_back(std::move(s));
    return round;
  };
}

}  // namespace saga::train
