#include "saga/plan/onnx/onnx_planner.hpp"

#include <array>
#include <chrono>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/plan/onnx/onnx_file.hpp"

namespace saga::plan {

struct OnnxPlanner::Graph {
  cv::dnn::Net net;
  std::string path;
  std::vector<cv::Mat> outputs;
};

namespace {

const std::vector<std::string>& output_names() {
  static const std::vector<std::string> names{"refinement", "score"};
  return names;
}

}  // namespace

std::unique_ptr<OnnxPlanner> OnnxPlanner::from_file(const std::string& path, const OnnxPlannerOptions& options) {
  if (!std::filesystem::is_regular_file(path))
    throw error("ONNX model '", path, "' does not exist (saga export --model models/saga.pt --onnx ", path,
                " writes one)");
  const std::string bytes = read_file(path, "ONNX model");
  const auto meta = onnx_metadata(bytes, path);
  const auto format = meta.find("saga_format"), config = meta.find("saga_config");
  if (format == meta.end() || format->second != "saga-onnx" || config == meta.end())
    throw error("ONNX model '", path, "' has no saga metadata (saga_format = saga-onnx and the model's "
                "configuration): export it with saga export, which records how to read its inputs and outputs");
  model::ModelConfig mc = model::ModelConfig::from_yaml(config->second, path + " (saga_config metadata)");
  onnx_check_tensors(bytes, path);
  auto graph = std::make_unique<Graph>();
  graph->path = path;
  try {
    graph->net = cv::dnn::readNetFromONNX(bytes.data(), bytes.size());
    graph->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    graph->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    throw error("OpenCV's DNN module cannot import ONNX model '", path, "': ", e.what());
  }
  if (options.threads > 0) cv::setNumThreads(options.threads);
  auto planner = std::unique_ptr<OnnxPlanner>(new OnnxPlanner(std::move(graph), mc, options));
  // One pass on a blank frame: the graph must answer N x 9 refinements and N scores.
  std::vector<float> depth(static_cast<std::size_t>(mc.input_width) * mc.input_height, 1.0f), u, score;
  const float obs[9] = {0, 0, 0, 0, 0, 0, 1, 0, 0};
  planner->forward(depth.data(), obs, u, score);
  return planner;
}

OnnxPlanner::OnnxPlanner(std::unique_ptr<Graph> graph, model::ModelConfig config, const OnnxPlannerOptions& options)
    : graph_(std::move(graph)), config_(std::move(config)) {
  decoding_ = LatticeDecoding::at_speed(config_.lattice, config_.limits, options.speed_mps, config_.max_depth_m,
                                        config_.goal_scale_m, config_.input_width, config_.input_height);
  depth_.resize(static_cast<std::size_t>(config_.input_width) * config_.input_height);
}

OnnxPlanner::~OnnxPlanner() = default;

std::string OnnxPlanner::name() const { return "onnx:" + model::to_string(config_.arch); }

void OnnxPlanner::forward(const float* depth, const float* obs, std::vector<float>& u, std::vector<float>& score) {
  const int n = decoding_.anchors.size();
  Graph& g = *graph_;
  try {
    const int depth_shape[] = {1, 1, config_.input_height, config_.input_width};
    const int obs_shape[] = {1, 9};
    // cv::Mat headers over the caller's buffers: setInput copies them.
    g.net.setInput(cv::Mat(4, depth_shape, CV_32F, const_cast<float*>(depth)), "depth");
    g.net.setInput(cv::Mat(2, obs_shape, CV_32F, const_cast<float*>(obs)), "observation");
    g.net.forward(g.outputs, output_names());
  } catch (const cv::Exception& e) {
    throw error("ONNX model '", g.path, "' failed in OpenCV's DNN module: ", e.what());
  }
  if (g.outputs.size() != 2 || g.outputs[0].total() != static_cast<std::size_t>(9 * n) ||
      g.outputs[1].total() != static_cast<std::size_t>(n) || g.outputs[0].type() != CV_32F ||
      g.outputs[1].type() != CV_32F)
    throw error("ONNX model '", g.path, "' answers ", g.outputs.size() > 0 ? g.outputs[0].total() : 0, " and ",
                g.outputs.size() > 1 ? g.outputs[1].total() : 0, " values, not ", 9 * n, " refinements and ", n,
                " scores (float32) for its ", n, " anchors");
  const auto* pu = g.outputs[0].ptr<float>();
  const auto* ps = g.outputs[1].ptr<float>();
  u.assign(pu, pu + 9 * n);
  score.assign(ps, ps + n);
}

PlanResult OnnxPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  std::array<float, 9> obs;
  network_inputs(r, decoding_, depth_.data(), obs);
  forward(depth_.data(), obs.data(), u_, score_);
  PlanResult result = lattice_answer(decoding_, u_.data(), score_.data(), r);
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
