#include "saga/plan/safety/depth_filter.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "saga/core/error.hpp"

namespace saga::plan {

void DepthFilterOptions::validate() const {
  if (!(min_support >= 1 && min_support <= 8))
    throw error("depth_filter.min_support must be in [1, 8] neighbours, got ", min_support);
  require_in_range("depth_filter.", "tolerance", tolerance, 0.001, 10.0, " (relative depth)");
  if (!(median_radius >= 0 && median_radius <= 5))
    throw error("depth_filter.median_radius must be in [0, 5] px, got ", median_radius);
}

DepthFilterOptions read_depth_filter_options(const Config& config) {
  DepthFilterOptions o;
  SectionReader(config.section("depth_filter"), config.source() + ": depth_filter")
      .field("enabled", o.enabled)
      .field("min_support", o.min_support)
      .field("tolerance", o.tolerance)
      .field("median_radius", o.median_radius)
      .finish();
  o.validate();
  return o;
}

world::DepthImage filter_speckles(const world::DepthImage& in, const DepthFilterOptions& o) {
  o.validate();
  if (in.depth.size() != static_cast<size_t>(in.width) * static_cast<size_t>(in.height))
    throw error("depth filter: a ", in.width, "x", in.height, " image has ", in.depth.size(), " pixels");
  world::DepthImage out = in;
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) {
      const float z = in.at(u, v);
      if (!world::DepthImage::is_hit(z)) continue;
      const float tol = static_cast<float>(o.tolerance) * z;
      int support = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int x = u + du, y = v + dv;
          if ((du == 0 && dv == 0) || x < 0 || y < 0 || x >= in.width || y >= in.height) continue;
          const float n = in.at(x, y);
          support += world::DepthImage::is_hit(n) && std::abs(n - z) <= tol;
        }
      if (support < o.min_support) out.depth[static_cast<size_t>(v) * in.width + u] = world::DepthImage::kNoHit;
    }
  if (o.median_radius == 0) return out;
  const world::DepthImage kept = out;
  const int r = o.median_radius;
  std::vector<float> window;
  window.reserve(static_cast<size_t>((2 * r + 1) * (2 * r + 1)));
  for (int v = 0; v < in.height; ++v)
    for (int u = 0; u < in.width; ++u) {
      const float z = kept.at(u, v);
      if (!world::DepthImage::is_hit(z)) continue;
      const float tol = static_cast<float>(o.tolerance) * z;
      window.clear();
      for (int y = std::max(0, v - r); y <= std::min(in.height - 1, v + r); ++y)
        for (int x = std::max(0, u - r); x <= std::min(in.width - 1, u + r); ++x) {
          const float n = kept.at(x, y);
          if (world::DepthImage::is_hit(n) && std::abs(n - z) <= tol) window.push_back(n);
        }
      const auto mid = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
      std::nth_element(window.begin(), mid, window.end());
      out.depth[static_cast<size_t>(v) * in.width + u] = *mid;
    }
  return out;
}

DepthFilterPlanner::DepthFilterPlanner(std::unique_ptr<Planner> base, const DepthFilterOptions& options)
    : base_(std::move(base)), options_(options) {
  if (!base_) throw error("the depth filter needs a base planner");
  options_.validate();
}

PlanResult DepthFilterPlanner::plan(const PlanRequest& request) {
  if (!request.depth) return base_->plan(request);  // the base names what is missing
  filtered_ = filter_speckles(*request.depth, options_);
  PlanRequest r = request;
  r.depth = &filtered_;
  return base_->plan(r);
}

}  // namespace saga::plan
