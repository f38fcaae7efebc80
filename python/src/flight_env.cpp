// saga.FlightEnv: the closed-loop simulator one depth frame at a time. The episode is saga eval's
// own (sim::run_episode), run on a thread of its own whose planner asks Python for each answer:
// step(action) hands the answer over and waits for the next frame, so a flight stepped with the
// planner's own choice is the benchmark's flight, and nothing of the loop is written twice.
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "bindings.hpp"
#include "map_handle.hpp"
#include "saga/bench/evaluation.hpp"
#include "saga/core/error.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/simulator.hpp"

namespace saga::python {

namespace {

struct Aborted {};  // thrown into the episode's thread by reset() and close()

// What the planner is asked at a frame, and what the env's own planner proposes.
struct Question {
  world::DepthImage depth;
  plan::PlanRequest request;  // its depth pointer is into `depth`
  std::optional<plan::PlanResult> proposal;
};

// One question at a time between the episode's thread and Python.
class Channel {
 public:
  // The episode's side: ask and wait for the answer.
  plan::PlanResult ask(const plan::PlanRequest& r, std::optional<plan::PlanResult> proposal) {
    std::unique_lock<std::mutex> lock(mutex_);
    question_ = std::make_unique<Question>();
    question_->depth = *r.depth;
    question_->request = r;
    question_->request.depth = &question_->depth;
    question_->request.world = nullptr;
    question_->proposal = std::move(proposal);
    phase_ = kAsking;
    cv_.notify_all();
    cv_.wait(lock, [this] { return phase_ == kAnswered || abort_; });
    if (abort_) throw Aborted{};
    phase_ = kRunning;
    return std::move(answer_);
  }
  void finish(std::optional<sim::EpisodeResult> result, std::exception_ptr failure) {
    std::lock_guard<std::mutex> lock(mutex_);
    result_ = std::move(result);
    failure_ = failure;
    phase_ = kDone;
    cv_.notify_all();
  }
  // Python's side (the GIL released): wait for a question or the end.
  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return phase_ == kAsking || phase_ == kDone; });
    if (failure_) std::rethrow_exception(failure_);
  }
  void answer(plan::PlanResult a) {
    std::lock_guard<std::mutex> lock(mutex_);
    answer_ = std::move(a);
    phase_ = kAnswered;
    cv_.notify_all();
  }
  void abort() {
    std::lock_guard<std::mutex> lock(mutex_);
    abort_ = true;
    cv_.notify_all();
  }
  bool asking() const { return phase_ == kAsking; }
  bool done() const { return phase_ == kDone; }
  const Question& question() const { return *question_; }
  const sim::EpisodeResult& result() const { return *result_; }

 private:
  enum Phase { kRunning, kAsking, kAnswered, kDone };
  std::mutex mutex_;
  std::condition_variable cv_;
  Phase phase_ = kRunning;
  bool abort_ = false;
  std::unique_ptr<Question> question_;
  plan::PlanResult answer_;
  std::optional<sim::EpisodeResult> result_;
  std::exception_ptr failure_;
};

// The episode's planner: the env's own planner proposes, Python decides.
class SteppedPlanner final : public plan::Planner {
 public:
  SteppedPlanner(Channel& channel, plan::Planner* proposer) : channel_(channel), proposer_(proposer) {}
  plan::PlanResult plan(const plan::PlanRequest& r) override {
    std::optional<plan::PlanResult> proposal;
    if (proposer_) proposal = proposer_->plan(r);
    return channel_.ask(r, std::move(proposal));
  }
  std::string name() const override { return proposer_ ? proposer_->name() : "python"; }
  void reset() override {
    if (proposer_) proposer_->reset();
  }

 private:
  Channel& channel_;
  plan::Planner* proposer_;
};

}  // namespace

class FlightEnv {
 public:
  FlightEnv(const MapHandle& map, const py::object& start, const py::object& goal, double speed,
            const py::object& config, const py::object& planner, const std::string& models_dir) {
    if (!map.exact) throw error("FlightEnv flies on an exact map (saga.Map.generate or a YAML map), not a point cloud");
    Config defaults;
    const Config& c = config_of(config, defaults);
    world::MapSpec spec = map.spec;
    if (!start.is_none()) spec.start = vec3(start, "start");
    if (!goal.is_none()) spec.goal = vec3(goal, "goal");
    world_ = std::make_shared<world::GeometricWorld>(spec);
    simulator_ = sim::Simulator(c);
    episode_ = simulator_.episode_at(speed);
    speed_ = speed;
    if (!planner.is_none()) {
      if (!py::isinstance<py::str>(planner))
        throw py::type_error("FlightEnv: planner is a planner name (str) or None, got " + std::string(py::str(py::type::of(planner))));
      name_ = planner.cast<std::string>();
      plan::FlightStackConfig stack = plan::read_flight_stack_config(c, models_dir);
      stack.guide.fence_to_region(sim::flight_region(spec, episode_));  // as saga eval
      proposer_ = plan::make_flight_planner(name_, stack, speed);
    }
  }
  ~FlightEnv() { stop(); }

  py::tuple reset() {
    stop();
    channel_ = std::make_unique<Channel>();
    stepped_ = std::make_unique<SteppedPlanner>(*channel_, proposer_.get());
    thread_ = std::thread([this] {
      try {
        channel_->finish(simulator_.fly(*world_, *stepped_, episode_), nullptr);
      } catch (const Aborted&) {
        channel_->finish(std::nullopt, nullptr);
      } catch (...) {
        channel_->finish(std::nullopt, std::current_exception());
      }
    });
    {
      py::gil_scoped_release unlocked;
      channel_->wait();
    }
    last_distance_ = (world_->spec().goal - world_->spec().start).norm();
    py::dict info;  // Gymnasium's reset() -> (observation, info)
    info["start"] = to_numpy(world_->spec().start);
    info["goal"] = to_numpy(world_->spec().goal);
    info["speed_mps"] = speed_;
    return py::make_tuple(channel_->done() ? py::object(py::none()) : observation(), info);
  }

  py::tuple step(const py::object& action) {
    if (!channel_ || !channel_->asking())
      throw error("FlightEnv.step: call reset() first (the episode has ended or not begun)");
    channel_->answer(answer_of(action));
    {
      py::gil_scoped_release unlocked;
      channel_->wait();
    }
    if (channel_->done()) {
      const sim::EpisodeResult& r = channel_->result();
      const Vec3 end = r.trace.back().position;
      const double distance = (world_->spec().goal - end).norm();
      const double reward = last_distance_ - distance;
      py::dict info;
      bench::EpisodeRecord rec;
      rec.planner = name_.empty() ? "python" : name_;
      rec.speed = speed_;
      rec.map_seed = world_->spec().seed;
      bench::record_flight(r, episode_, rec);
      info["outcome"] = sim::to_string(r.outcome);
      info["record"] = rec;
      if (!r.error.empty()) info["error"] = r.error;
      const bool truncated = r.outcome == sim::EpisodeOutcome::kTimeout;
      return py::make_tuple(py::none(), reward, !truncated, truncated, info);
    }
    const Vec3 p = channel_->question().request.position_world;
    const double distance = (world_->spec().goal - p).norm();
    const double reward = last_distance_ - distance;
    last_distance_ = distance;
    return py::make_tuple(observation(), reward, false, false, py::dict());
  }

  void close() { stop(); }

 private:
  void stop() {
    if (channel_) channel_->abort();
    if (thread_.joinable()) {
      py::gil_scoped_release unlocked;
      thread_.join();
    }
    channel_.reset();
  }

  py::dict observation() const {
    const Question& q = channel_->question();
    py::dict o;
    py::array_t<float> depth({q.depth.height, q.depth.width});
    std::copy(q.depth.depth.begin(), q.depth.depth.end(), depth.mutable_data());
    o["depth"] = depth;
    o["velocity"] = to_numpy(q.request.velocity_body);
    o["acceleration"] = to_numpy(q.request.accel_body);
    o["goal"] = to_numpy(q.request.goal_body);
    o["position"] = to_numpy(q.request.position_world);
    py::array_t<double> R({3, 3});
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R.mutable_data()[3 * i + j] = q.request.R_wb(i, j);
    o["attitude"] = R;
    o["time"] = q.request.time_s;
    if (q.proposal) o["proposal"] = *q.proposal;
    return o;
  }

  // None: the env's planner's own choice; an int: that candidate of its proposal; a Trajectory:
  // flown as it is (body frame, from the vehicle at the frame's time).
  plan::PlanResult answer_of(const py::object& action) const {
    const Question& q = channel_->question();
    if (action.is_none() || py::isinstance<py::int_>(action)) {
      if (!q.proposal) throw error("FlightEnv.step: an env without a planner takes a Trajectory, not ", action.is_none() ? "None" : "an index");
      plan::PlanResult r = *q.proposal;
      if (!action.is_none()) {
        long long i = -1;
        try {
          i = action.cast<long long>();
        } catch (const py::cast_error&) {  // beyond 64 bits
        }
        if (i < 0 || i >= static_cast<long long>(r.candidates.size()))
          throw error("FlightEnv.step: candidate ", i, " of ", r.candidates.size(), " proposed");
        r.chosen = static_cast<int>(i);
        r.status = plan::PlanStatus::kOk;
      }
      return r;
    }
    if (py::isinstance<Trajectory>(action)) {
      const Trajectory& t = action.cast<const Trajectory&>();
      plan::PlanResult r;
      r.candidates.push_back(plan::manoeuvre(t.is_quintic() ? plan::PlanSource::kLattice : plan::PlanSource::kSpline, t));
      r.chosen = 0;
      return r;
    }
    throw py::type_error("FlightEnv.step: the action is None (the planner's choice), a candidate index or a saga.Trajectory, got " +
                         std::string(py::str(py::type::of(action))));
  }

  std::shared_ptr<world::GeometricWorld> world_;
  sim::Simulator simulator_;
  sim::EpisodeConfig episode_;  // at the environment's speed
  double speed_ = 0.0;
  std::string name_;
  std::unique_ptr<plan::Planner> proposer_;
  std::unique_ptr<Channel> channel_;
  std::unique_ptr<SteppedPlanner> stepped_;
  std::thread thread_;
  double last_distance_ = 0.0;
};

void bind_flight_env(py::module_& m) {
  py::class_<FlightEnv>(m, "FlightEnv",
                        "saga eval's closed loop one depth frame at a time: reset() gives the first frame's "
                        "observation, step(action) flies to the next.\n\n"
                        "Observation (a dict; in Gymnasium's terms a Dict space): depth Box(0, inf, (H, W), float32), "
                        "metres of z-depth, inf for no return, H x W the camera's; velocity, acceleration, goal "
                        "Box(-inf, inf, (3,), float64) in the body frame (x forward, y left, z up; m/s, m/s^2, m); "
                        "position Box((3,), float64), metres, world frame; attitude Box((3, 3), float64), R_wb, the "
                        "body's axes in the world frame; time a float, seconds since the start; proposal the "
                        "planner's PlanResult for this frame (only where the env has a planner).\n\n"
                        "Action: None (the planner's own choice), an int (Discrete(len(proposal.candidates)): that "
                        "candidate of the proposal), or a Trajectory (body frame, from the vehicle at the frame's "
                        "time), flown until the next frame.")
      .def(py::init<const MapHandle&, const py::object&, const py::object&, double, const py::object&, const py::object&,
                    const std::string&>(),
           py::arg("map"), py::arg("start") = py::none(), py::arg("goal") = py::none(), py::arg("speed") = 4.0,
           py::arg("config") = py::none(), py::arg("planner") = "saga", py::arg("models_dir") = "",
           "planner proposes at each frame (None: the actions are Trajectories only)")
      .def("reset", &FlightEnv::reset,
           "a new flight from the start, as Gymnasium's reset: (observation, info). The observation is the first "
           "frame's (depth, velocity, acceleration, goal in the body frame, position, attitude, time, the planner's "
           "proposal); info holds the map's start and goal (world frame, m) and the speed (m/s)")
      .def("step", &FlightEnv::step, py::arg("action") = py::none(),
           "(observation, reward, terminated, truncated, info): reward is the progress towards the goal (m); at the "
           "end info holds the outcome and the Record saga eval would write")
      .def("close", &FlightEnv::close);
}

}  // namespace saga::python
