// The C++ snippet of docs/architecture.md ("From C++"), built against an installed saga: the planner stack saga eval flies,
// one depth frame, one plan.
#include <iostream>

#include "saga/plan/stack/flight_planner.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer_planner MODELS_DIR\n";
    return 2;
  }
  // The stack of `saga eval --planners saga+check` at 4 m/s, its settings the built-in defaults
  // (read_flight_stack_config(saga::Config::load("my.yaml")) reads a file instead).
  saga::plan::FlightStackConfig config = saga::plan::read_flight_stack_config(saga::Config(), argv[1]);
  auto planner = saga::plan::make_flight_planner("saga+check", config, /*speed_mps=*/4.0);

  // One depth frame (here rendered from a seeded pillar map; on a vehicle, the camera's).
  const saga::world::GeometricWorld world(saga::world::generate_pillars({}, 7));
  saga::Pose pose;
  pose.position = world.spec().start;
  const saga::world::DepthImage depth = saga::world::DepthCamera(config.camera).render(world, pose);

  saga::plan::PlanRequest request;
  request.depth = &depth;
  request.velocity_body = saga::Vec3(2, 0, 0);                          // m/s, body frame
  request.goal_body = world.spec().goal - world.spec().start;           // m, body frame (yaw 0)
  const saga::plan::PlanResult plan = planner->plan(request);
  const saga::plan::Candidate& chosen = plan.best();                    // a body-frame quintic
  std::cout << "consumer_planner: " << planner->name() << " chose " << saga::plan::to_string(chosen.source)
            << " " << chosen.anchor << ", " << chosen.trajectory.duration() << " s to ("
            << chosen.trajectory.position(chosen.trajectory.duration()).transpose() << "), " << plan.latency_ms
            << " ms\n";
  return plan.status == saga::plan::PlanStatus::kOk && chosen.trajectory.duration() > 0 ? 0 : 1;
}
