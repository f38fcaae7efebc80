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
                               cv::Scalar(160, 0, 160), cv::Scalar(0, 140, 220), cv::Scalar(120, 120, 120)};
constexpr int kColourCount = 6;

// A planner's name without its "+check" suffix: NAME and NAME+check share a colour.
std::string base_name(const std::string& name) {
  const std::string suffix = "+check";
  return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0
             ? name.substr(0, name.size() - suffix.size())
             : name;
}
bool checked(const std::string& name) { return base_name(name) != name; }

// The colour of `name` among `names`: one per base name, in order of first appearance.
cv::Scalar colour_of(const std::vector<std::string>& names, const std::string& name) {
  std::vector<std::string> bases;
  for (const auto& n : names)
    if (std::find(bases.begin(), bases.end(), base_name(n)) == bases.end()) bases.push_back(base_name(n));
  const auto it = std::find(bases.begin(), bases.end(), base_name(name));
  const size_t k = it == bases.end() ? bases.size() : static_cast<size_t>(it - bases.begin());
  return kColours[k % kColourCount];
}

void save(const cv::Mat& img, const std::string& path) {
  std::vector<uchar> buf;
  // zlib's best compression: a third smaller than OpenCV's default, a few ms more a figure.
  if (!cv::imencode(".png", img, buf, {cv::IMWRITE_PNG_COMPRESSION, 9})) throw error("cannot encode '", path, "'");
  write_file_atomically(path, std::string(buf.begin(), buf.end()));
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
  // The legend as wide as its longest name and as tall as its rows need (the plot keeps 480 x 550).
  int widest = 0;
  for (const auto& n : names) {
    int baseline = 0;
    widest = std::max(widest, cv::getTextSize(n, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width);
  }
  const int R = std::max(210, 56 + widest), L = 70, T = 40, B = 60;
  const int W = 550 + R, H = std::max(480, T + 40 + 22 * static_cast<int>(names.size()));
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  // An empty shard is valid: its chart has the axes and says that it holds no episodes.
  const double vmin = speeds.empty() ? 0.0 : speeds.front();
  const double vmax = std::max(speeds.empty() ? 0.0 : speeds.back(), vmin + 1.0);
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
  if (records.empty())
    cv::putText(img, "no episodes", cv::Point(W / 2 - 110, H / 2), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  for (size_t n = 0; n < names.size(); ++n) {
    // NAME thick with filled markers, NAME+check in the same colour, thin with open markers.
    const cv::Scalar col = colour_of(names, names[n]);
    const bool thin = checked(names[n]);
    std::vector<cv::Point> pts;
    for (double v : speeds) {
      int eps = 0, ok = 0;
      for (const auto& r : records)
        if (r.planner == names[n] && r.speed == v) ++eps, ok += r.outcome == sim::EpisodeOutcome::kSuccess;
      if (eps > 0) pts.push_back(px(v, static_cast<double>(ok) / eps));
    }
    for (size_t k = 1; k < pts.size(); ++k) cv::line(img, pts[k - 1], pts[k], col, thin ? 1 : 2, cv::LINE_AA);
    for (const auto& p : pts) cv::circle(img, p, 4, col, thin ? 1 : cv::FILLED, cv::LINE_AA);
    const int y = T + 20 + 22 * static_cast<int>(n);
    cv::line(img, cv::Point(W - R + 15, y), cv::Point(W - R + 40, y), col, thin ? 1 : 2);
    cv::circle(img, cv::Point(W - R + 27, y), 4, col, thin ? 1 : cv::FILLED, cv::LINE_AA);
    cv::putText(img, names[n], cv::Point(W - R + 46, T + 25 + 22 * static_cast<int>(n)), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  save(img, path);
}

void write_trajectories_png(const std::vector<EpisodeRecord>& records, const world::MapSpec& map, double speed,
                            int episode, const std::string& path) {
  world::TopViewOptions opt;
  std::vector<std::string> names;
  for (const auto& r : records)
    if (r.speed == speed && r.episode == episode) names.push_back(r.planner);
  for (const auto& r : records) {
    if (r.speed != speed || r.episode != episode) continue;
    opt.paths.push_back(r.path);
    // One colour per base planner; its +check flight a lighter shade of it.
    const cv::Scalar c = colour_of(names, r.planner);
    const double mix = checked(r.planner) ? 0.45 : 0.0;
    const auto shade = [&](int k) { return static_cast<int>(c[k] + mix * (255 - c[k])); };
    opt.path_colours.push_back(Eigen::Vector3i(shade(0), shade(1), shade(2)));
    opt.path_labels.push_back(r.planner + " (" + sim::to_string(r.outcome) + ")");
  }
  world::write_top_view(map, path, opt);
}

}  // namespace saga::bench
