// One planning step of the stack `saga eval` flies as "saga+check", from a program of your own: a
// depth frame rendered at the start of pillar map 7, the vehicle at rest, the goal 10 m ahead.
// docs/architecture.md shows the part between the markers; the build compiles this file
// (target plan_one_frame), so that part compiles too. Usage: plan_one_frame [MODELS_DIR]
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "saga/core/config.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

int main(int argc, char** argv) try {
  const std::string models = argc > 1 ? argv[1] : "models";
  const saga::world::MapSpec map = saga::world::generate_pillars(saga::world::PillarsConfig{}, 7);
  const saga::world::GeometricWorld world(map);
  saga::Pose pose;
  pose.position = map.start;
  pose.yaw_rad = std::atan2(map.goal.y() - map.start.y(), map.goal.x() - map.start.x());
  const saga::world::DepthImage depth = saga::world::DepthCamera(saga::world::CameraConfig{}).render(world, pose);
  const saga::Vec3 velocity_body = saga::Vec3::Zero(), accel_body = saga::Vec3::Zero();
  const saga::Vec3 goal_body(10, 0, 0), position = pose.position;
  const saga::Mat3 R_wb = saga::Mat3(Eigen::AngleAxisd(pose.yaw_rad, saga::Vec3::UnitZ()));
  const double stamp = 0.0;
  const saga::Config my_config;  // the defaults; saga::Config::load("my.yaml") reads a file of your own

  // docs:begin
  // The stack saga eval flies as "saga+check" at 4 m/s: the network, the depth check, the arrival stop.
  saga::plan::FlightStackConfig config = saga::plan::read_flight_stack_config(my_config, models);
  auto planner = saga::plan::make_flight_planner("saga+check", config, /*speed_mps=*/4.0);

  saga::plan::PlanRequest request;
  request.depth = &depth;                    // saga::world::DepthImage, 160x96, metres (+inf: no return)
  request.velocity_body = velocity_body;     // m/s, body frame (x forward, y left, z up)
  request.accel_body = accel_body;           // m/s^2
  request.goal_body = goal_body;             // m, goal relative to the vehicle
  request.position_world = position;         // odometry: the depth check's memory places its points by it
  request.R_wb = R_wb;
  request.time_s = stamp;
  const saga::plan::PlanResult plan = planner->plan(request);
  const saga::Trajectory& trajectory = plan.best().trajectory;  // body frame, from the vehicle at t = 0
  // docs:end

  const saga::Vec3 end = trajectory.position(trajectory.duration());
  std::printf("%s: status %d, candidate %d of %zu, %.2f s to (%.2f, %.2f, %.2f) m (body), %.2f ms\n",
              planner->name().c_str(), static_cast<int>(plan.status), plan.chosen, plan.candidates.size(),
              trajectory.duration(), end.x(), end.y(), end.z(), plan.latency_ms);
  return 0;
} catch (const std::exception& e) {  // saga::Error names what was wrong; anything else too
  std::fprintf(stderr, "plan_one_frame: error: %s\n", e.what());
  return 2;
}
