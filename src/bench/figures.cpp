#include "saga/bench/figures.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/world/image_io.hpp"
#include "saga/world/map_io.hpp"

namespace saga::bench {

namespace {
const cv::Scalar kColours[] = {cv::Scalar(40, 40, 220), cv::Scalar(220, 120, 0), cv::Scalar(0, 160, 0),
                               cv::Scalar(160, 0, 160), cv::Scalar(0, 140, 220)};

void save(const cv::Mat& img, const std::string& path) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf)) throw error("cannot encode '", path, "'");
  world::write_file_atomically(path, std::string(buf.begin(), buf.end()));
}
}  // namespace

void write_success_rate_png(const std::vector<EpisodeRecord>& records, const std::string& path) {
  std::vector<std::string> names;
  std::vector<double> speeds;
  for (const auto& r : records) {
    if (std::find(names.begin(), names.end(), r.planner) == names.end()) names.push_back(r.planner);
    if (std::find(speeds.begin(), speeds.end(), r.speed) == speeds.end()) speeds.push_back(r.speed);
  }
  std::sort(speeds.begin(), speeds.end());
  const int W = 720, H = 480, L = 70, R = 170, T = 40, B = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double vmin = speeds.front(), vmax = std::max(speeds.back(), vmin + 1.0);
  auto px = [&](double v, double rate) {
    return cv::Point(static_cast<int>(L + (v - vmin) / (vmax - vmin) * (W - L - R)),
                     static_cast<int>(H - B - rate * (H - T - B)));
  };
  for (int k = 0; k <= 10; ++k) {
    const double rate = k / 10.0;
    cv::line(img, px(vmin, rate), px(vmax, rate), cv::Scalar(225, 225, 225), 1);
    cv::putText(img, std::to_string(k * 10) + "%", px(vmin, rate) + cv::Point(-50, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (double v : speeds) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    cv::putText(img, buf, px(v, 0) + cv::Point(-6, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "max speed (m/s)", cv::Point(W / 2 - 80, H - 15), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, "success rate", cv::Point(10, 25), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t n = 0; n < names.size(); ++n) {
    const cv::Scalar col = kColours[n % 5];
    std::vector<cv::Point> pts;
    for (double v : speeds) {
      int eps = 0, ok = 0;
      for (const auto& r : records)
        if (r.planner == names[n] && r.speed == v) ++eps, ok += r.outcome == sim::EpisodeOutcome::kSuccess;
      if (eps > 0) pts.push_back(px(v, static_cast<double>(ok) / eps));
    }
    for (size_t k = 1; k < pts.size(); ++k) cv::line(img, pts[k - 1], pts[k], col, 2, cv::LINE_AA);
    for (const auto& p : pts) cv::circle(img, p, 4, col, cv::FILLED, cv::LINE_AA);
    cv::line(img, cv::Point(W - R + 15, T + 20 + 22 * static_cast<int>(n)), cv::Point(W - R + 40, T + 20 + 22 * static_cast<int>(n)), col, 2);
    cv::putText(img, names[n], cv::Point(W - R + 46, T + 25 + 22 * static_cast<int>(n)), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  save(img, path);
}

void write_trajectories_png(const std::vector<EpisodeRecord>& records, const world::MapSpec& map, double speed,
                            int episode, const std::string& path) {
  world::TopViewOptions opt;
  std::vector<std::string> names;
  for (const auto& r : records) {
    if (r.speed != speed || r.episode != episode) continue;
    opt.paths.push_back(r.path);
    opt.path_colours.push_back(Eigen::Vector3i(static_cast<int>(kColours[names.size() % 5][0]),
                                               static_cast<int>(kColours[names.size() % 5][1]),
                                               static_cast<int>(kColours[names.size() % 5][2])));
    opt.path_labels.push_back(r.planner + " (" + sim::to_string(r.outcome) + ")");
    names.push_back(r.planner);
  }
  world::write_top_view(map, path, opt);
}

}  // namespace saga::bench
