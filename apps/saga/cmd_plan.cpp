// saga plan: one planning step of a model (LibTorch) or an exported network (ONNX, OpenCV's DNN
// module) on a depth image, the candidates as JSON.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/core/error.hpp"
#ifdef SAGA_WITH_TORCH
#include "saga/plan/learned/learned_planner.hpp"
#endif
#include "saga/plan/onnx/onnx_planner.hpp"
#include "saga/plan/stack/flight_stack.hpp"
#include "saga/plan/stack/planner_registry.hpp"
#include "saga/sim/episode.hpp"
#include "saga/world/image_io.hpp"

namespace saga::cli {

namespace {

struct PlanArgs {
  std::string model;
  std::string models_dir;  // "": plan::find_models_dir's
  std::string onnx;
  std::string depth;
  std::string state = "0,0,0,0,0,0";
  std::string goal;
  double speed = 0.0;
  bool as_flown = false;
  ConfigOptions config;
};

nlohmann::json json_vec(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

// A number, or null where it is not finite (JSON has no NaN or inf).
nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void run_plan(const PlanArgs& a) {
  const auto s = parse_numbers(a.state, "--state VX,VY,VZ,AX,AY,AZ", 6, 6);
  const auto g = parse_numbers(a.goal, "--goal GX,GY,GZ", 3, 3);
  const Config config = load_config(a.config);
  if (a.model.empty() == a.onnx.empty()) throw error("saga plan: give --model FILE.pt or --onnx FILE.onnx (one of them)");
  std::unique_ptr<plan::Planner> planner;
  int cols = 0;
  double speed = 0, horizon = 0;
  if (!a.onnx.empty()) {
    plan::OnnxPlannerOptions opt;
    opt.speed_mps = a.speed;
    auto onnx = plan::OnnxPlanner::from_file(a.onnx, opt);
    cols = onnx->model_config().lattice.cols, speed = onnx->limits().max_speed_mps, horizon = onnx->horizon();
    planner = std::move(onnx);
  } else {
#ifdef SAGA_WITH_TORCH
    plan::LearnedPlannerOptions opt;
    opt.speed_mps = a.speed;
    // A model's name (saga, yopo, ...) as saga eval takes it: MODELS/NAME.pt, found as saga eval
    // finds it (--models-dir, $SAGA_MODELS_DIR, ./models, the install's or the build's).
    std::string path = a.model;
    if (!std::filesystem::exists(path) && path.find('/') == std::string::npos && path.find('.') == std::string::npos)
      path = plan::find_models_dir(a.models_dir) + "/" + path + ".pt";
    auto learned = plan::LearnedPlanner::from_file(path, opt);
    cols = learned->model_config().lattice.cols, speed = learned->limits().max_speed_mps, horizon = learned->horizon();
    planner = std::move(learned);
#else
    throw error("saga plan --model: this build has no LibTorch; plan with an exported network (--onnx FILE)");
#endif
  }
  // --as-flown: the network inside the depth check and the arrival stop, as saga eval and saga demo
  // fly it (the check's memory then holds this one frame).
  if (a.as_flown)
    planner = plan::wrap_flight_stack(std::move(planner), /*check=*/true, plan::read_flight_stack_config(config), a.speed);
  const world::DepthImage depth = world::read_depth_png_mm(a.depth);
  plan::PlanRequest req;
  req.depth = &depth;
  req.velocity_body = Vec3(s[0], s[1], s[2]);
  req.accel_body = Vec3(s[3], s[4], s[5]);
  req.goal_body = Vec3(g[0], g[1], g[2]);
  planner->plan(req);  // warm-up: the first call allocates
  planner->reset();    // and the check forgets the warm-up's frame and turn
  const plan::PlanResult r = planner->plan(req);
  nlohmann::ordered_json out;
  out["planner"] = planner->name();
  out["status"] = plan::to_string(r.status);
  if (!r.error.empty()) out["error"] = r.error;
  out["speed_mps"] = speed;
  out["horizon_s"] = horizon;
  out["latency_ms"] = r.latency_ms;
  out["chosen"] = r.chosen;
  if (r.chosen >= 0) out["chosen_source"] = plan::to_string(r.best().source);
  if (std::isfinite(r.look_yaw_rad)) out["look_yaw_deg"] = rad2deg(r.look_yaw_rad);
  nlohmann::ordered_json candidates = nlohmann::ordered_json::array();
  for (const auto& c : r.candidates) {
    nlohmann::ordered_json j;
    j["source"] = plan::to_string(c.source);
    if (c.source == plan::PlanSource::kLattice) {
      j["anchor"] = c.anchor;
      j["row"] = c.anchor / cols;
      j["col"] = c.anchor % cols;
    }
    j["score"] = json_number(c.score);  // the check's own manoeuvres have no predicted score
    j["position"] = json_vec(c.terminal_body.position);
    j["velocity"] = json_vec(c.terminal_body.velocity);
    j["acceleration"] = json_vec(c.terminal_body.acceleration);
    candidates.push_back(j);
  }
  out["candidates"] = candidates;
  if (r.chosen >= 0) {
    const Quintic& q = r.best().trajectory.quintic();
    nlohmann::ordered_json coefficients = nlohmann::ordered_json::array();
    for (int k = 0; k < 3; ++k) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (int m = 0; m < 6; ++m) row.push_back(q.coeffs()(k, m));
      coefficients.push_back(row);
    }
    out["trajectory"] = {{"frame", "body"}, {"duration_s", q.duration()}, {"coefficients_increasing_powers", coefficients}};
  }
  std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace

void register_plan(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  auto* cmd = app.add_subcommand("plan", "one planning step on a depth image; prints the candidates as JSON");
  cmd->add_option("--model", a->model, "a model file (saga train), or a model's name (saga, saga-noppe, yopo, ...) in the models folder");
  cmd->add_option("--models-dir", a->models_dir,
                  "folder of the models named by --model (default: $SAGA_MODELS_DIR, else ./models, else the models saga was built or installed with)");
  cmd->add_option("--onnx", a->onnx, "an exported network (saga export) instead, run by OpenCV's DNN module");
  cmd->add_option("--depth", a->depth, "16-bit depth PNG in millimetres (saga render)")->required();
  cmd->add_option("--state", a->state, "VX,VY,VZ,AX,AY,AZ in the body frame")->capture_default_str();
  cmd->add_option("--goal", a->goal, "GX,GY,GZ: goal relative to the vehicle, body frame (m)")->required();
  cmd->add_option("--speed", a->speed, "flight speed (m/s); default the training speed")->check(CLI::Range(plan::kMinFlightSpeedMps, plan::kMaxFlightSpeedMps));
  cmd->add_flag("--as-flown", a->as_flown,
                "choose as saga eval and saga demo fly: through the depth check (section check) and the arrival stop");
  add_config_options(*cmd, a->config);
  cmd->callback([a]() { run_plan(*a); });
}

}  // namespace saga::cli
