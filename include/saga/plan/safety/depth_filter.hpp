#pragma once
// A filter on the depth frame, before any planner sees it (section `depth_filter`; off by default,
// the paper's ideal camera needs none), in two passes as a stereo pipeline's post-processing:
// 1. speckles: a return is kept when at least min_support of its 8 neighbours lie on the same
//    surface (|z_n - z| <= tolerance z); an isolated return, as an active stereo camera's
//    false-near speckles are, becomes no return (a stereo matcher's speckle removal, kept to one
//    pixel's neighbourhood);
// 2. noise (median_radius > 0): each kept return becomes the median of the kept returns of its
//    (2r + 1)^2 window that lie on its surface, so that depth edges stay where they are while the
//    disparity noise of a surface averages down.
#include <memory>

#include "saga/core/config.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

struct DepthFilterOptions {
  bool enabled = false;
  int min_support = 2;     // of the 8 neighbours
  double tolerance = 0.3;  // relative depth difference of the same surface
  int median_radius = 2;   // the noise pass's window half-width (px); 0 = none

  void validate() const;  // throws saga::Error naming depth_filter.KEY
};

DepthFilterOptions read_depth_filter_options(const Config& config);  // section `depth_filter`, validated

// The filtered image: returns without support become DepthImage::kNoHit, then the median pass.
world::DepthImage filter_speckles(const world::DepthImage& depth, const DepthFilterOptions& options);

// Plans on the filtered frame with `base`.
class DepthFilterPlanner : public Planner {
 public:
  DepthFilterPlanner(std::unique_ptr<Planner> base, const DepthFilterOptions& options);
  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return base_->name(); }
  void reset() override { base_->reset(); }

 private:
  std::unique_ptr<Planner> base_;
  DepthFilterOptions options_;
  world::DepthImage filtered_;  // the last frame's, alive while the base plans on it
};

}  // namespace saga::plan
