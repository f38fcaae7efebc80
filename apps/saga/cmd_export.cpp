// saga export: a model file as ONNX (docs/deployment.md), written by the PyTorch twin from the
// model's own weights (saga's Python package's saga.onnx_export over saga.torch, Debian's python3-torch
// and python3-onnx),
// then checked by a second runtime: OpenCV's DNN module runs the file against this build's
// LibTorch network on seeded and rendered inputs.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/core/error.hpp"
#include "saga/core/process.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/inference.hpp"
#include "saga/model/model_file.hpp"
#include "saga/plan/onnx/onnx_planner.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::cli {

namespace {

struct ExportArgs {
  std::string model;
  std::string onnx;
  int opset = 13;
  double tolerance = 1e-4;
  ConfigOptions config;
};

// A python3 that imports torch, yaml and onnx: $SAGA_PYTHON, python3 on PATH, Debian's.
std::string find_python() {
  std::vector<std::string> candidates;
  if (const char* p = std::getenv("SAGA_PYTHON"); p && *p) candidates.emplace_back(p);
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  SpawnOptions quiet;
  quiet.quiet = true;
  for (const auto& py : candidates)
    if (run_process({py, "-c", "import torch, yaml, onnx"}, quiet) == 0) return py;
  throw error("saga export needs a Python 3 with torch, yaml and onnx (Debian: apt-get install python3-torch "
              "python3-yaml python3-onnx; or name one with SAGA_PYTHON=...)");
}

// The exporter, saga's Python package's onnx_export.py: beside this executable's install
// (PREFIX/bin/saga: PREFIX/share/saga/python/saga) or build (BUILD/apps/saga/saga: BUILD/python/saga),
// else in the source tree this build was made from.
std::string find_script() {
  namespace fs = std::filesystem;
  std::vector<fs::path> places;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    places.push_back(exe.parent_path() / "../share/saga/python/saga/onnx_export.py");
    places.push_back(exe.parent_path() / "../../python/saga/onnx_export.py");
  }
#ifdef SAGA_SOURCE_DIR
  places.push_back(fs::path(SAGA_SOURCE_DIR) / "python/saga/onnx_export.py");
#endif
  std::string looked;
  for (const auto& p : places) {
    if (fs::is_regular_file(p)) return fs::weakly_canonical(p).string();
    looked += (looked.empty() ? "" : ", ") + p.lexically_normal().string();
  }
  throw error("saga export: the exporter (saga's Python package's onnx_export.py) is not found; looked in ", looked,
              " (cmake --install puts it in PREFIX/share/saga/python/saga)");
}

// Runs the exporter by its path with the interpreter's own sys.path less the current folder, so
// that neither saga's C++ extension nor PYTHONPATH is needed and a torch.py in the working folder
// cannot shadow PyTorch.
const char* const kRunByPath =
    "import runpy, sys; sys.path = [p for p in sys.path if p not in ('', '.')]; "
    "script = sys.argv[1]; sys.argv = sys.argv[1:]; runpy.run_path(script, run_name='__main__')";

// The largest difference between the two runtimes' outputs over seeded inputs and frames
// rendered in a seeded pillar map.
double compare_runtimes(model::LoadedModel& loaded, const std::string& onnx_path, const Config& config) {
  loaded.net->eval();
  model::InferenceNet torch_net(*loaded.net);
  const model::ModelConfig& mc = torch_net.config();
  auto onnx = plan::OnnxPlanner::from_file(onnx_path);
  const int H = mc.input_height, W = mc.input_width, N = mc.lattice.rows * mc.lattice.cols;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), sym(-1.0f, 1.0f);
  const world::GeometricWorld world(world::generate_map("pillars", config, 7));
  const world::CameraConfig cam = world::read_camera(config);
  if (cam.intrinsics.width != W || cam.intrinsics.height != H)
    throw error("saga export: the camera (section camera) is ", cam.intrinsics.width, "x", cam.intrinsics.height,
                ", the model's input ", W, "x", H, ": give the model's camera with --config or --set");
  const world::DepthCamera camera(cam);
  double worst = 0;
  std::vector<float> u, score;
  for (int k = 0; k < 16; ++k) {
    torch::Tensor depth = torch::empty({1, 1, H, W}, torch::kFloat32);
    float* d = depth.data_ptr<float>();
    if (k < 8) {  // seeded noise
      for (int i = 0; i < H * W; ++i) d[i] = unit(rng);
    } else {  // what the camera sees along the map's route
      const world::MapSpec& spec = world.spec();
      const double s = (k - 8) / 8.0;
      const Vec3 p = spec.start + s * (spec.goal - spec.start) + Vec3(0, 2.0 * sym(rng), 0);
      const double yaw = std::atan2(spec.goal.y() - p.y(), spec.goal.x() - p.x()) + 0.4 * sym(rng);
      const world::DepthImage frame = camera.render(world, Pose{p, yaw, 0.0, 0.0});
      model::depth_into_tensor(frame.depth.data(), W, H, mc.max_depth_m, d);
    }
    float obs[9];
    for (float& o : obs) o = sym(rng);
    const model::InferenceOutput a = torch_net.run(depth, obs);
    onnx->forward(d, obs, u, score);
    for (int i = 0; i < 9 * N; ++i) worst = std::max(worst, static_cast<double>(std::abs(a.u[i] - u[i])));
    for (int i = 0; i < N; ++i) worst = std::max(worst, static_cast<double>(std::abs(a.score[i] - score[i])));
  }
  return worst;
}

void run_export(const ExportArgs& a) {
  if (a.model.empty() || a.onnx.empty()) throw error("saga export: give --model FILE.pt and --onnx OUT.onnx");
  if (a.opset < 11 || a.opset > 17) throw error("saga export: --opset ", a.opset, " is out of range [11, 17]");
  if (!(a.tolerance > 0) || !std::isfinite(a.tolerance))
    throw error("saga export: --tolerance must be a positive number, got ", a.tolerance);
  const Config config = load_config(a.config);
  // Refused by name before the exporter starts; the same network is then the reference.
  model::LoadedModel loaded = model::load_model(a.model, "saga train --arch saga --out RUN (then --model RUN/model.pt)");
  if (std::filesystem::is_directory(a.onnx)) throw error("saga export: --onnx '", a.onnx, "' is a folder");
  ensure_parent(a.onnx);
  const std::string python = find_python(), script = find_script();
  const int rc = run_process({python, "-c", kRunByPath, script, a.model, a.onnx, "--opset", std::to_string(a.opset),
                              "--check"});
  if (rc != 0) throw error("saga export: the exporter (", script, ") failed with exit status ", rc);
  const double worst = compare_runtimes(loaded, a.onnx, config);
  std::cout << "saga export: " << a.onnx << " checked by OpenCV's DNN module against LibTorch on 16 inputs (8 "
            << "seeded, 8 rendered): largest difference " << worst << " (bound " << a.tolerance << ")\n";
  if (!(worst <= a.tolerance))
    throw error("saga export: OpenCV's DNN module differs from LibTorch by ", worst, " on ", a.onnx, " (bound ",
                a.tolerance, "): the file is written but does not reproduce the network");
}

}  // namespace

void register_export(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "write a model as ONNX and check it with OpenCV's DNN module");
  cmd->add_option("--model", a->model, "model file (saga train)")->required();
  cmd->add_option("--onnx", a->onnx, "the ONNX file to write")->required();
  cmd->add_option("--opset", a->opset, "ONNX opset")->capture_default_str();
  cmd->add_option("--tolerance", a->tolerance, "largest difference allowed between LibTorch and OpenCV")
      ->capture_default_str();
  add_config_options(*cmd, a->config);
  cmd->callback([a]() { run_export(*a); });
}

}  // namespace saga::cli
