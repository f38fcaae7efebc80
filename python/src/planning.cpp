// saga.Planner (every name saga eval takes, as it flies), its results and trajectories, and
// saga.cost (the training cost J of given candidates on a map).
#include <cmath>
#include <memory>

#include "bindings.hpp"
#include "map_handle.hpp"
#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/world/image_io.hpp"

namespace saga::python {

namespace {

// A planner as Python holds it: the stack, the camera size its frames must have.
struct PyPlanner {
  std::unique_ptr<plan::Planner> planner;
  int width = 0, height = 0;
  std::string name;
};

// A depth frame from numpy: float metres (inf: no return) or uint16 millimetres (0: no return),
// shaped as the camera's (height, width).
world::DepthImage depth_from(const py::object& obj, int width, int height) {
  const py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error("depth: expected a numpy array, got " + std::string(py::str(py::type::of(obj))));
  if (a.ndim() != 2 || a.shape(0) != height || a.shape(1) != width)
    throw error("depth: expected a (", height, ", ", width, ") image (the camera's height and width), got ",
                a.ndim() == 2 ? "(" + std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + ")"
                              : std::to_string(a.ndim()) + " dimensions");
  world::DepthImage img;
  img.width = width;
  img.height = height;
  img.depth.resize(static_cast<size_t>(width) * height);
  if (a.dtype().is(py::dtype::of<std::uint16_t>())) {
    const auto mm = py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>::ensure(a);
    for (size_t i = 0; i < img.depth.size(); ++i) img.depth[i] = world::depth_from_millimetres(mm.data()[i]);
  } else if (a.dtype().kind() == 'f') {
    const auto m = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    std::copy(m.data(), m.data() + img.depth.size(), img.depth.begin());  // NaN and negatives: refused by the planner
  } else {
    throw py::type_error("depth: expected float metres or uint16 millimetres, got dtype " + std::string(py::str(a.dtype())));
  }
  return img;
}

Mat3 attitude_of(const py::object& obj) {
  if (obj.is_none()) return Mat3::Identity();
  const auto a = finite_doubles(obj, "attitude");
  // Degrees, as every angle of saga's interfaces (Camera.render's pose, saga render --pose, the configuration).
  if (a.size() == 1) return world_from_body(Pose{Vec3::Zero(), deg2rad(a.data()[0]), 0.0, 0.0});
  if (a.size() == 3)
    return world_from_body(Pose{Vec3::Zero(), deg2rad(a.data()[0]), deg2rad(a.data()[1]), deg2rad(a.data()[2])});
  if (a.size() != 9)
    throw error("attitude: expected yaw_deg, (yaw_deg, pitch_deg, roll_deg) in degrees or a 3x3 R_wb, got ", a.size(),
                " numbers");
  Mat3 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = a.data()[3 * i + j];
  if (!(R.transpose() * R).isApprox(Mat3::Identity(), 1e-6) || R.determinant() < 0)
    throw error("attitude: the 3x3 matrix is not a rotation");
  return R;
}

// Positions, velocities or accelerations of `t` at the times `times` (a number or an array).
py::object sample(const Trajectory& t, const py::object& times, int derivative) {
  const auto at = [&](double s) {
    return derivative == 0 ? t.position(s) : derivative == 1 ? t.velocity(s) : t.acceleration(s);
  };
  const auto ts = finite_doubles(times, "t");
  if (ts.ndim() == 0) return to_numpy(at(ts.data()[0]));
  py::array_t<double> out({ts.size(), static_cast<py::ssize_t>(3)});
  for (py::ssize_t i = 0; i < ts.size(); ++i) {
    const Vec3 v = at(ts.data()[i]);
    for (int k = 0; k < 3; ++k) out.mutable_data()[3 * i + k] = v(k);
  }
  return std::move(out);
}

}  // namespace

void bind_planning(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory", "a body-frame trajectory from the vehicle at t = 0 (a quintic, or a "
                                          "classical planner's B-spline)")
      .def_property_readonly("duration", &Trajectory::duration)
      .def_property_readonly("is_quintic", &Trajectory::is_quintic)
      .def("position", [](const Trajectory& t, const py::object& s) { return sample(t, s, 0); }, py::arg("t"))
      .def("velocity", [](const Trajectory& t, const py::object& s) { return sample(t, s, 1); }, py::arg("t"))
      .def("acceleration", [](const Trajectory& t, const py::object& s) { return sample(t, s, 2); }, py::arg("t"))
      .def("coefficients", [](const Trajectory& t) {
        const Quintic& q = t.quintic();  // throws saga::Error for a B-spline
        py::array_t<double> out({3, 6});
        for (int k = 0; k < 3; ++k)
          for (int j = 0; j < 6; ++j) out.mutable_data()[6 * k + j] = q.coeffs()(k, j);
        return out;
      }, "the quintic's coefficients, 3 x 6, increasing powers of t");

  py::class_<plan::Candidate>(m, "Candidate",
                              "one candidate motion of a plan: a lattice anchor's trajectory (or a manoeuvre's, such "
                              "as the brake) in the body frame at the plan's time (x forward, y left, z up; metres, "
                              "seconds), its end state and the score it was ranked by")
      .def_property_readonly("source", [](const plan::Candidate& c) { return std::string(plan::to_string(c.source)); },
                             "what made it: the network's lattice, a manoeuvre, a classical planner (a string)")
      .def_readonly("anchor", &plan::Candidate::anchor, "the lattice token (row-major), -1 for a manoeuvre")
      .def_readonly("score", &plan::Candidate::score, "the predicted cost, lower is better (NaN for a manoeuvre)")
      .def_property_readonly("position", [](const plan::Candidate& c) { return to_numpy(c.terminal_body.position); },
                             "the end position, float64 array of shape (3,), metres, body frame")
      .def_property_readonly("velocity", [](const plan::Candidate& c) { return to_numpy(c.terminal_body.velocity); },
                             "the end velocity, float64 (3,), m/s, body frame")
      .def_property_readonly("acceleration",
                             [](const plan::Candidate& c) { return to_numpy(c.terminal_body.acceleration); },
                             "the end acceleration, float64 (3,), m/s^2, body frame")
      .def_readonly("trajectory", &plan::Candidate::trajectory, "the motion itself (a Trajectory, t in seconds from the plan)");

  py::class_<plan::PlanResult>(m, "PlanResult",
                               "what one Planner.plan call gives: a status, every candidate it ranked (body frame at "
                               "the plan's time), the one chosen, and how long planning took")
      .def_property_readonly("status", [](const plan::PlanResult& r) { return plan::to_string(r.status); },
                             "'ok', or why there is no plan (a string; `error` says more)")
      .def_readonly("error", &plan::PlanResult::error, "what went wrong, '' when status is 'ok'")
      .def_readonly("chosen", &plan::PlanResult::chosen, "index into candidates, -1 when none")
      .def_readonly("candidates", &plan::PlanResult::candidates, "every Candidate the planner ranked, a list")
      .def_readonly("latency_ms", &plan::PlanResult::latency_ms, "wall time of the plan call, milliseconds")
      .def_property_readonly(
          "look_yaw_deg", [](const plan::PlanResult& r) { return r.look_yaw_rad * 180.0 / kPi; },
          "a heading change the planner asks for (degrees, body frame, left positive), NaN for none")
      .def_property_readonly(
          "steer_goal", [](const plan::PlanResult& r) -> py::object {
            if (!r.steer_goal_body.allFinite()) return py::none();
            return to_numpy(r.steer_goal_body);
          },
          "the goal a +guide planner steered towards (body frame, m), None for the request's own")
      .def_readonly("stall", &plan::PlanResult::stall, "this plan began the guide's escape from a stall")
      .def_property_readonly("best", [](const plan::PlanResult& r) -> py::object {
        if (r.chosen < 0) return py::none();
        return py::cast(r.best());
      }, "the chosen Candidate, None when none")
      .def("__repr__", [](const plan::PlanResult& r) {
        std::string s = "PlanResult(status=" + plan::to_string(r.status) + ", chosen=" + std::to_string(r.chosen);
        if (r.chosen >= 0) s += std::string(", source=") + plan::to_string(r.best().source) + ", score=" + std::to_string(r.best().score);
        return s + ", candidates=" + std::to_string(r.candidates.size()) + ", latency_ms=" + std::to_string(r.latency_ms) + ")";
      });

  py::class_<PyPlanner>(m, "Planner", "a planner by the names saga eval takes (saga, yopo+check, saga+guide, ego-planner, expert, "
                                      "a .pt file...), wrapped as it flies: the depth check, the arrival stop, the filter")
      .def(py::init([](const std::string& name, double speed, const py::object& config, const std::string& models_dir) {
             Config defaults;
             const plan::FlightStackConfig stack = plan::read_flight_stack_config(config_of(config, defaults), models_dir);
             PyPlanner p;
             p.planner = plan::make_flight_planner(name, stack, speed);
             p.width = stack.camera.intrinsics.width;
             p.height = stack.camera.intrinsics.height;
             p.name = name;
             return p;
           }),
           py::arg("name"), py::arg("speed") = 0.0, py::arg("config") = py::none(), py::arg("models_dir") = "")
      .def_property_readonly("name", [](const PyPlanner& p) { return p.planner->name(); })
      .def(
          "plan",
          [](PyPlanner& p, const py::object& depth, const py::object& goal, const py::object& velocity,
             const py::object& acceleration, const py::object& position, const py::object& attitude,
             const py::object& time, const std::shared_ptr<MapHandle>& map) {
            const world::DepthImage img = depth_from(depth, p.width, p.height);
            plan::PlanRequest r;
            r.depth = &img;
            r.goal_body = vec3(goal, "goal");
            r.velocity_body = vec3(velocity, "velocity");
            r.accel_body = vec3(acceleration, "acceleration");
            r.position_world = vec3(position, "position");
            r.R_wb = attitude_of(attitude);
            if (!time.is_none()) r.time_s = number_of(time, "time");
            if (map) r.world = map->world.get();  // the expert's privilege
            py::gil_scoped_release unlocked;
            return p.planner->plan(r);
          },
          py::arg("depth"), py::arg("goal"), py::arg("velocity") = py::make_tuple(0, 0, 0),
          py::arg("acceleration") = py::make_tuple(0, 0, 0), py::arg("position") = py::make_tuple(0, 0, 0),
          py::arg("attitude") = py::none(), py::arg("time") = py::none(), py::arg("map") = nullptr,
          "one planning step. depth: the camera's frame, an (H, W) array of the Camera's size (float32 metres, inf "
          "for no return, or uint16 millimetres, 0 for no return, as saga render writes); goal, velocity and acceleration: 3 numbers "
          "each (m, m/s, m/s^2) in the body frame (x forward, y "
          "left, z up); position (m, world frame) and attitude (yaw_deg, (yaw_deg, pitch_deg, roll_deg) in degrees, or "
          "a 3x3 R_wb) where the vehicle is; time for the "
          "planners that keep a path between frames; map only for the expert")
      .def("reset", [](PyPlanner& p) { p.planner->reset(); }, "a new flight: forget the frames seen");

  m.def(
      "cost",
      [](const MapHandle& map, const std::vector<Trajectory>& trajectories, const py::object& goal,
         const py::object& position, const py::object& attitude, const py::object& config) {
        Config defaults;
        const CostWeights w = read_cost_weights(config_of(config, defaults));
        const Vec3 g = vec3(goal, "goal"), p = vec3(position, "position");
        const Mat3 R = attitude_of(attitude);
        for (const auto& t : trajectories)
          if (!t.is_quintic()) throw error("cost: the training cost is defined for quintic candidates, got a B-spline");
        std::vector<TrajectoryCost> out(trajectories.size());
        {
          py::gil_scoped_release unlocked;
          const auto distance = [&map](const Vec3& x) { return map.world->distance(x); };
          for (size_t i = 0; i < trajectories.size(); ++i)
            out[i] = trajectory_cost(trajectories[i].quintic(), g, R, p, w, distance);
        }
        py::list rows;
        for (const auto& c : out) {
          py::dict d;
          d["total"] = c.total, d["smoothness"] = c.smoothness, d["acceleration"] = c.acceleration;
          d["safety"] = c.safety, d["goal"] = c.goal, d["goal_lateral"] = c.goal_lateral, d["barrier"] = c.barrier;
          rows.append(d);
        }
        return rows;
      },
      py::arg("map"), py::arg("trajectories"), py::arg("goal"), py::arg("position"), py::arg("attitude") = py::none(),
      py::arg("config") = py::none(),
      "the training cost J (section cost's weights) of body-frame quintics from a vehicle at position and attitude, "
      "on the map's exact distances: total and the unweighted terms, one dict a trajectory");
}

}  // namespace saga::python
