#include "saga/bench/figures.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "saga/bench/tables.hpp"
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

namespace {

// One line of a chart: a value (and optionally an interval) at each speed it flew.
struct Series {
  std::string name;
  std::vector<double> speed, value, lower, upper;  // lower/upper empty: no interval
  int episodes = 0;                                // the flights behind each point (the legend's n)
};

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

// A chart by speed in the house style: a title, the y axis from ymin to ymax (as percent where
// `percent`), one point per speed a planner flew (NAME thick with filled markers, NAME+check thin
// with open ones, in NAME's colour), error bars where a series has an interval, the legend beside
// the plot with each planner's flights a point, a note under the axis. The speeds sit half a step
// in from the axis' ends, and each planner's points are shifted a few pixels sideways so that
// equal values and their intervals stay apart.
void write_chart(const std::string& title, const std::string& note, bool percent, double ymin, double ymax, double tick,
                 const std::vector<double>& speeds, const std::vector<Series>& series, const std::string& path) {
  const auto text_width = [](const std::string& t, double scale) {
    int baseline = 0;
    return cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
  };
  std::vector<std::string> names, labels;
  for (const auto& s : series) names.push_back(s.name);
  int widest = 0;
  for (const auto& s : series) {
    labels.push_back(s.name + (s.episodes > 0 ? " (n=" + std::to_string(s.episodes) + ")" : ""));
    widest = std::max(widest, text_width(labels.back(), 0.45));
  }
  const int R = std::max(210, 56 + widest), L = 70, T = 56, B = 70;
  const int W = 550 + R, H = std::max(480, T + 40 + 22 * static_cast<int>(series.size()));
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  // Half a step of padding at each end (one speed: half a metre a second).
  double step = 1.0;
  for (size_t k = 1; k < speeds.size(); ++k) step = std::min(step, speeds[k] - speeds[k - 1]);
  const double vmin = (speeds.empty() ? 0.0 : speeds.front()) - step / 2;
  const double vmax = (speeds.empty() ? 1.0 : speeds.back()) + step / 2;
  if (!(ymax > ymin)) ymax = ymin + 1.0;
  auto px = [&](double v, double y) {
    return cv::Point(static_cast<int>(L + (v - vmin) / (vmax - vmin) * (W - L - R)),
                     static_cast<int>(H - B - (y - ymin) / (ymax - ymin) * (H - T - B)));
  };
  const int ticks = static_cast<int>(std::lround((ymax - ymin) / tick));
  for (int k = 0; k <= ticks; ++k) {
    const double y = ymin + tick * k;
    cv::line(img, px(vmin, y), px(vmax, y), grid, 1);
    const std::string label = percent ? std::to_string(static_cast<int>(std::lround(100 * y))) + "%" : format("%g", y);
    cv::putText(img, label, px(vmin, y) + cv::Point(-8 - text_width(label, 0.4), 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1,
                cv::LINE_AA);
  }
  cv::line(img, px(vmin, ymin), px(vmax, ymin), black, 1);
  cv::line(img, px(vmin, ymin), px(vmin, ymax), black, 1);
  for (double v : speeds) {
    const std::string label = format("%g", v);
    cv::line(img, px(v, ymin), px(v, ymin) + cv::Point(0, 4), black, 1);
    cv::putText(img, label, px(v, ymin) + cv::Point(-text_width(label, 0.45) / 2, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, black,
                1, cv::LINE_AA);
  }
  cv::putText(img, "max speed (m/s)", cv::Point(L + (W - L - R) / 2 - 60, H - B + 42), cv::FONT_HERSHEY_SIMPLEX, 0.5, black,
              1, cv::LINE_AA);
  cv::putText(img, title, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, note, cv::Point(10, H - 10), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  if (series.empty())
    cv::putText(img, "no episodes", cv::Point(W / 2 - 110, H / 2), cv::FONT_HERSHEY_SIMPLEX, 0.7, black, 1, cv::LINE_AA);
  for (size_t n = 0; n < series.size(); ++n) {
    const Series& s = series[n];
    const cv::Scalar col = colour_of(names, s.name);
    const bool thin = checked(s.name);
    const int shift = static_cast<int>(std::lround((static_cast<double>(n) - (series.size() - 1) / 2.0) * 4.0));
    std::vector<cv::Point> pts;
    for (size_t k = 0; k < s.speed.size(); ++k) {
      if (!std::isfinite(s.value[k])) continue;  // a mean over no successful flight: no point
      const cv::Point p = px(s.speed[k], s.value[k]) + cv::Point(shift, 0);
      pts.push_back(p);
      if (k < s.lower.size()) {
        const cv::Point lo = px(s.speed[k], s.lower[k]) + cv::Point(shift, 0), hi = px(s.speed[k], s.upper[k]) + cv::Point(shift, 0);
        cv::line(img, lo, hi, col, 1, cv::LINE_AA);
        cv::line(img, lo - cv::Point(3, 0), lo + cv::Point(3, 0), col, 1);
        cv::line(img, hi - cv::Point(3, 0), hi + cv::Point(3, 0), col, 1);
      }
    }
    for (size_t k = 1; k < pts.size(); ++k) cv::line(img, pts[k - 1], pts[k], col, thin ? 1 : 2, cv::LINE_AA);
    for (const auto& p : pts) {
      if (thin) cv::circle(img, p, 4, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
      cv::circle(img, p, 4, col, thin ? 1 : cv::FILLED, cv::LINE_AA);
    }
    const int y = T + 20 + 22 * static_cast<int>(n);
    cv::line(img, cv::Point(W - R + 15, y), cv::Point(W - R + 40, y), col, thin ? 1 : 2);
    cv::circle(img, cv::Point(W - R + 27, y), 4, col, thin ? 1 : cv::FILLED, cv::LINE_AA);
    cv::putText(img, labels[n], cv::Point(W - R + 46, y + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  save(img, path);
}

// The speeds of `records`, ascending, and one series per planner in the tables' order.
std::vector<double> speeds_of(const std::vector<EpisodeRecord>& records) {
  std::vector<double> speeds;
  for (const auto& r : records)
    if (std::find(speeds.begin(), speeds.end(), r.speed) == speeds.end()) speeds.push_back(r.speed);
  std::sort(speeds.begin(), speeds.end());
  return speeds;
}

// One series per planner of a metric of its aggregates; the legend's n is the flights a point
// where every speed has the same number (else the fewest).
std::vector<Series> series_of(const std::vector<EpisodeRecord>& records,
                              const std::function<double(const Aggregate&)>& value, bool wilson) {
  const auto table = aggregate(records);
  std::vector<Series> out;
  for (const auto& name : planner_order(records)) {
    Series s;
    s.name = name;
    s.episodes = -1;
    for (double v : speeds_of(records)) {
      const auto it = table.find({v, name});
      if (it == table.end()) continue;
      const Aggregate& a = it->second;
      s.speed.push_back(v);
      s.value.push_back(value(a));
      if (wilson) {
        const auto [lo, hi] = wilson_interval(a.successes, a.episodes);
        s.lower.push_back(lo);
        s.upper.push_back(hi);
      }
      s.episodes = s.episodes < 0 ? a.episodes : std::min(s.episodes, a.episodes);
    }
    s.episodes = std::max(s.episodes, 0);
    out.push_back(std::move(s));
  }
  return out;
}

// A round grid step (1, 2 or 5 times a power of ten) that covers [0, 1.1 top] in 4 to 10 steps.
double grid_step(const std::vector<Series>& series) {
  double top = 0.0;
  for (const auto& s : series)
    for (double v : s.value)
      if (std::isfinite(v)) top = std::max(top, v);
  if (!(top > 0.0)) return 0.1;
  const double rough = 1.1 * top / 6.0, decade = std::pow(10.0, std::floor(std::log10(rough)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * decade >= rough) return m * decade;
  return 10.0 * decade;
}

}  // namespace

void write_success_rate_png(const std::vector<EpisodeRecord>& records, const std::string& path) {
  const auto series = series_of(records, [](const Aggregate& a) { return static_cast<double>(a.successes) / a.episodes; },
                                /*wilson=*/true);
  write_chart("Success rate by speed", "bars: Wilson 95% intervals; n: flights a point (seeded maps, one a flight)",
              /*percent=*/true, 0.0, 1.0, 0.1, speeds_of(records), series, path);
}

void write_metric_pngs(const std::vector<EpisodeRecord>& records, const std::string& dir) {
  const auto speeds = speeds_of(records);
  struct Figure {
    const char* file;
    const char* title;
    const char* note;
    std::function<double(const Aggregate&)> value;
  };
  const std::vector<Figure> figures = {
      {"min_safety.png", "Min. Safety (m): the closest obstacle, mean over successful flights",
       "the ground not counted; no point where no flight succeeded", [](const Aggregate& a) { return a.min_safety; }},
      {"time.png", "Time Consumption (s), mean over successful flights", "start to arrival",
       [](const Aggregate& a) { return a.time; }},
      {"latency.png", "Planning latency (ms), mean over all flights",
       "wall time of a plan on the machine that flew it (depends on its load)", [](const Aggregate& a) { return a.latency; }},
  };
  for (const auto& f : figures) {
    const auto series = series_of(records, f.value, /*wilson=*/false);
    const double step = grid_step(series);
    double top = 0.0;
    for (const auto& s : series)
      for (double v : s.value)
        if (std::isfinite(v)) top = std::max(top, v);
    write_chart(f.title, f.note, /*percent=*/false, 0.0, step * std::max(1.0, std::ceil(1.1 * top / step)), step, speeds,
                series, dir + "/" + f.file);
  }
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
