#include "saga/world/image_io.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/world/map_io.hpp"

namespace saga::world {

namespace {

void write_png(const std::string& path, const cv::Mat& image) {
  const std::filesystem::path target(path);
  if (target.has_parent_path() && !std::filesystem::exists(target.parent_path()))
    throw error("cannot write '", path, "': folder '", target.parent_path().string(), "' does not exist");
  // Encode in memory, then write atomically.
  std::vector<uchar> buf;
  if (!cv::imencode(".png", image, buf)) throw error("cannot encode PNG for '", path, "'");
  write_file_atomically(path, std::string(buf.begin(), buf.end()));
}

}  // namespace

namespace {
cv::Mat depth_to_mm(const DepthImage& image) {
  cv::Mat m(image.height, image.width, CV_16UC1);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) m.at<std::uint16_t>(v, u) = depth_to_millimetres(image.at(u, v));
  return m;
}

DepthImage mm_to_depth(const cv::Mat& m) {
  DepthImage img;
  img.width = m.cols;
  img.height = m.rows;
  img.depth.resize(static_cast<size_t>(m.cols) * m.rows);
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u)
      img.depth[static_cast<size_t>(v) * m.cols + u] = depth_from_millimetres(m.at<std::uint16_t>(v, u));
  return img;
}
}  // namespace

void write_depth_png_mm(const DepthImage& image, const std::string& path) { write_png(path, depth_to_mm(image)); }

std::string encode_depth_png_mm(const DepthImage& image, int compression) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", depth_to_mm(image), buf, {cv::IMWRITE_PNG_COMPRESSION, std::clamp(compression, 0, 9)}))
    throw error("cannot encode a depth PNG");
  return std::string(buf.begin(), buf.end());
}

DepthImage decode_depth_png_mm(const char* png, std::size_t size, const std::string& what) {
  // The header first: a PNG that claims 100000 x 100000 pixels is refused before any decoder
  // allocates for it, and anything else than a PNG by name.
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size < 33 || std::memcmp(png, kSignature, 8) != 0 || std::memcmp(png + 12, "IHDR", 4) != 0)
    throw error(what, ": not a PNG file (expected a single-channel 16-bit PNG in millimetres, ROS 16UC1)");
  const auto be32 = [&](size_t at) {
    const auto* p = reinterpret_cast<const unsigned char*>(png + at);
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
  };
  const std::uint32_t w = be32(16), h = be32(20);
  if (w < 1 || h < 1 || w > kMaxDepthImageSide || h > kMaxDepthImageSide)
    throw error(what, ": a ", w, " x ", h, " image is out of range [1, ", kMaxDepthImageSide, "] pixels a side");
  if (size > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw error(what, ": ", size, " bytes is too large for a depth PNG");
  cv::Mat m;
  try {
    const cv::Mat raw(1, static_cast<int>(size), CV_8UC1, const_cast<char*>(png));
    m = cv::imdecode(raw, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    throw error(what, ": cannot decode the depth PNG: ", e.what());
  }
  if (m.empty()) throw error(what, ": cannot decode the depth PNG (corrupt or truncated data)");
  if (m.type() != CV_16UC1)
    throw error(what, ": must be a single-channel 16-bit PNG in millimetres (ROS 16UC1), got ", m.channels(),
                " channel(s) of ", m.elemSize1() * 8, " bit");
  return mm_to_depth(m);
}

DepthImage read_depth_png_mm(const std::string& path) {
  const std::string data = read_file(path, "depth image");
  return decode_depth_png_mm(data.data(), data.size(), "depth image '" + path + "'");
}

void write_depth_preview(const DepthImage& image, double max_range_m, const std::string& path) {
  cv::Mat gray(image.height, image.width, CV_8UC1);
  cv::Mat valid(image.height, image.width, CV_8UC1);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const float d = image.at(u, v);
      const bool hit = DepthImage::is_hit(d);
      // Near is red, far is blue.
      gray.at<uchar>(v, u) = hit ? static_cast<uchar>(255.0 * (1.0 - std::clamp(d / max_range_m, 0.0, 1.0))) : 0;
      valid.at<uchar>(v, u) = hit ? 255 : 0;
    }
  cv::Mat colour;
  cv::applyColorMap(gray, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), valid == 0);
  // Scale small images up so that they can be looked at.
  const int scale = std::max(1, 640 / std::max(1, image.width));
  cv::Mat big;
  cv::resize(colour, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  write_png(path, big);
}

namespace {

// A top view being drawn: the image and the map-to-pixel transform (x right, y up).
struct TopCanvas {
  const MapSpec& spec;
  double ppm;            // pixels per metre
  int margin;            // pixels around the map
  int W, H, map_bottom;  // the image's size, and the map's lowest row (the legend is below it)
  cv::Mat img;

  cv::Point px(const Vec3& p) const {
    return cv::Point(static_cast<int>(std::lround(margin + (p.x() - spec.bounds.min.x()) * ppm)),
                     static_cast<int>(std::lround(margin + (spec.bounds.max.y() - p.y()) * ppm)));
  }
};

// The map's outline and its obstacles' footprints.
void draw_obstacles(TopCanvas& canvas) {
  cv::Mat& img = canvas.img;
  const MapSpec& spec = canvas.spec;
  const double ppm = canvas.ppm;
  const auto px = [&](const Vec3& p) { return canvas.px(p); };
  cv::rectangle(img, px(Vec3(spec.bounds.min.x(), spec.bounds.max.y(), 0)),
                px(Vec3(spec.bounds.max.x(), spec.bounds.min.y(), 0)), cv::Scalar(180, 180, 180), 1);
  const cv::Scalar obstacle(60, 60, 60);
  for (const auto& o : spec.obstacles) {
    if (const auto* c = std::get_if<Cylinder>(&o)) {
      const int r = std::max(1, static_cast<int>(std::lround(c->radius * ppm)));
      // A tilted trunk shows as its footprint swept from the ground to the top of the region.
      const double z_top = std::min(c->top.z(), spec.bounds.max.z());
      const double s = (z_top - c->base.z()) / (c->top.z() - c->base.z());
      const Vec3 a = c->base + std::max(0.0, -c->base.z() / (c->top.z() - c->base.z())) * (c->top - c->base);
      const Vec3 b = c->base + std::clamp(s, 0.0, 1.0) * (c->top - c->base);
      cv::line(img, px(a), px(b), obstacle, 2 * r, cv::LINE_AA);
      cv::circle(img, px(a), r, obstacle, cv::FILLED, cv::LINE_AA);
    } else if (const auto* b = std::get_if<Box>(&o)) {
      const double cy = std::cos(b->yaw_rad), sy = std::sin(b->yaw_rad);
      std::vector<cv::Point> pts;
      for (const auto& s : {std::pair{1, 1}, std::pair{-1, 1}, std::pair{-1, -1}, std::pair{1, -1}}) {
        const double lx = s.first * b->half_extent.x(), ly = s.second * b->half_extent.y();
        pts.push_back(px(b->center + Vec3(cy * lx - sy * ly, sy * lx + cy * ly, 0)));
      }
      cv::fillConvexPoly(img, pts, obstacle, cv::LINE_AA);
    } else if (const auto* r = std::get_if<Ring>(&o)) {
      const Vec3 e(std::cos(r->yaw_rad), std::sin(r->yaw_rad), 0);
      const int t = std::max(1, static_cast<int>(std::lround(2 * r->tube_radius * ppm)));
      cv::line(img, px(r->center - r->semi_axis_h * e), px(r->center + r->semi_axis_h * e),
               cv::Scalar(200, 120, 0), t, cv::LINE_AA);
    }
  }
}

// The candidate fans (thin grey), then the path coloured by speed with its colour bar.
void draw_fans_and_speed(TopCanvas& canvas, const TopViewOptions& opt) {
  cv::Mat& img = canvas.img;
  const int W = canvas.W, H = canvas.H, margin = canvas.margin;
  const auto px = [&](const Vec3& p) { return canvas.px(p); };
  for (const auto& fan : opt.fans) {
    for (size_t k = 1; k < fan.size(); ++k)
      cv::line(img, px(fan[k - 1]), px(fan[k]), cv::Scalar(185, 185, 185), 1, cv::LINE_AA);
  }
  if (opt.speed_path.size() >= 2 && opt.speeds.size() == opt.speed_path.size()) {
    double vmax = opt.max_speed;
    for (double v : opt.speeds) vmax = std::max(vmax, v);
    cv::Mat lut(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) lut.at<uchar>(0, i) = static_cast<uchar>(i);
    cv::Mat colours;
    cv::applyColorMap(lut, colours, cv::COLORMAP_TURBO);
    auto colour_of = [&](double v) {
      const int i = std::clamp(static_cast<int>(255.0 * v / std::max(vmax, 1e-9)), 0, 255);
      const cv::Vec3b c = colours.at<cv::Vec3b>(0, i);
      return cv::Scalar(c[0], c[1], c[2]);
    };
    for (size_t k = 1; k < opt.speed_path.size(); ++k)
      cv::line(img, px(opt.speed_path[k - 1]), px(opt.speed_path[k]), colour_of(opt.speeds[k]), 3, cv::LINE_AA);
    // Colour bar, bottom right.
    const int x0 = W - 300, y0 = H - margin / 2 - 6;
    for (int i = 0; i < 200; ++i)
      cv::line(img, cv::Point(x0 + i, y0), cv::Point(x0 + i, y0 + 10), colour_of(vmax * i / 199.0), 1);
    char label[64];
    std::snprintf(label, sizeof(label), "0 - %.1f m/s", vmax);
    cv::putText(img, label, cv::Point(x0 + 205, y0 + 10), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
}

// The labelled paths and their legend below the map, on a panel of its own (the band of
// obstacles around the region reaches under it).
void draw_paths(TopCanvas& canvas, const TopViewOptions& opt) {
  cv::Mat& img = canvas.img;
  const int W = canvas.W, map_bottom = canvas.map_bottom;
  const auto px = [&](const Vec3& p) { return canvas.px(p); };
  const int rows = static_cast<int>(std::min(opt.path_labels.size(), opt.paths.size()));
  if (rows > 0) {
    int widest = 0;
    for (int n = 0; n < rows; ++n) {
      int baseline = 0;
      widest = std::max(widest, cv::getTextSize(opt.path_labels[n], cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline).width);
    }
    const cv::Rect panel(std::max(0, W - 308), map_bottom + 6, std::min(W, 26 + widest + 16), 16 * rows + 10);
    cv::rectangle(img, panel, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, panel, cv::Scalar(180, 180, 180), 1);
  }
  for (size_t n = 0; n < opt.paths.size(); ++n) {
    const auto& path_pts = opt.paths[n];
    const cv::Scalar col = n < opt.path_colours.size()
                               ? cv::Scalar(opt.path_colours[n].x(), opt.path_colours[n].y(), opt.path_colours[n].z())
                               : cv::Scalar(200, 60, 0);
    for (size_t k = 1; k < path_pts.size(); ++k) cv::line(img, px(path_pts[k - 1]), px(path_pts[k]), col, 2, cv::LINE_AA);
    if (n < opt.path_labels.size()) {
      const cv::Point at(W - 300, map_bottom + 20 + 16 * static_cast<int>(n));
      cv::line(img, at + cv::Point(0, -4), at + cv::Point(20, -4), col, 3);
      cv::putText(img, opt.path_labels[n], at + cv::Point(26, 0), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                  cv::LINE_AA);
    }
  }
}

// Start, goal, the scale bar and the title.
void draw_marks(TopCanvas& canvas) {
  cv::Mat& img = canvas.img;
  const MapSpec& spec = canvas.spec;
  const double ppm = canvas.ppm;
  const int H = canvas.H, margin = canvas.margin;
  const double w_m = spec.bounds.max.x() - spec.bounds.min.x();
  const auto px = [&](const Vec3& p) { return canvas.px(p); };
  cv::circle(img, px(spec.start), 7, cv::Scalar(0, 170, 0), cv::FILLED, cv::LINE_AA);
  cv::putText(img, "start", px(spec.start) + cv::Point(-18, -12), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 130, 0), 1, cv::LINE_AA);
  cv::drawMarker(img, px(spec.goal), cv::Scalar(0, 0, 220), cv::MARKER_STAR, 18, 2, cv::LINE_AA);
  cv::putText(img, "goal", px(spec.goal) + cv::Point(-14, -12), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 200), 1, cv::LINE_AA);
  // Scale bar: 10 m (or 1 m for small maps), bottom left.
  const double bar_m = w_m >= 20 ? 10.0 : 1.0;
  const cv::Point b0(margin, H - margin / 2), b1(margin + static_cast<int>(std::lround(bar_m * ppm)), H - margin / 2);
  cv::line(img, b0, b1, cv::Scalar(0, 0, 0), 3);
  cv::line(img, b0 + cv::Point(0, -5), b0 + cv::Point(0, 5), cv::Scalar(0, 0, 0), 2);
  cv::line(img, b1 + cv::Point(0, -5), b1 + cv::Point(0, 5), cv::Scalar(0, 0, 0), 2);
  cv::putText(img, std::to_string(static_cast<int>(bar_m)) + " m", b1 + cv::Point(8, 5), cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const std::string title = spec.generator + "  seed " + std::to_string(spec.seed) + "  " +
                            std::to_string(spec.obstacles.size()) + " obstacles";
  cv::putText(img, title, cv::Point(margin, margin / 2 + 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
}

}  // namespace

void write_top_view(const MapSpec& spec, const std::string& path, const TopViewOptions& opt) {
  const double ppm = opt.pixels_per_m;
  if (!(ppm > 0.0 && ppm <= 100.0)) throw error("top view pixels_per_m must be in (0, 100], got ", ppm);
  const int margin = 40;
  const double w_m = spec.bounds.max.x() - spec.bounds.min.x(), h_m = spec.bounds.max.y() - spec.bounds.min.y();
  if (!(w_m >= 0 && h_m >= 0 && std::isfinite(w_m) && std::isfinite(h_m)) || w_m * ppm > 1e5 || h_m * ppm > 1e5)
    throw error("top view of a ", w_m, " x ", h_m, " m map at ", ppm, " pixels per metre is too large");
  const int W = static_cast<int>(std::ceil(w_m * ppm)) + 2 * margin;
  // The legend gets rows of its own below the map, so that it never covers an obstacle.
  const int legend_rows = static_cast<int>(std::min(opt.path_labels.size(), opt.paths.size()));
  const int map_bottom = static_cast<int>(std::ceil(h_m * ppm)) + margin;
  const int H = map_bottom + margin + 16 * legend_rows;
  if (static_cast<double>(W) * H > 1e8) throw error("top view of ", W, "x", H, " pixels is too large");
  TopCanvas canvas{spec, ppm, margin, W, H, map_bottom, cv::Mat(H, W, CV_8UC3, cv::Scalar(255, 255, 255))};
  draw_obstacles(canvas);
  draw_fans_and_speed(canvas, opt);
  draw_paths(canvas, opt);
  draw_marks(canvas);
  write_png(path, canvas.img);
}

}  // namespace saga::world
