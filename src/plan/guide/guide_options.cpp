// The guide's options (saga/plan/guide/guided_planner.hpp): their checks, the geofence a flight's
// region gives, and section guide of a configuration.
#include <cmath>
#include <string>

#include "saga/core/error.hpp"
#include "saga/plan/guide/guided_planner.hpp"

namespace saga::plan {

void GuideOptions::validate() const {
  search.validate();
  if (fuse_every_frames < 1 || fuse_every_frames > 1000)
    throw error("guide.fuse_every_frames must be in [1, 1000], got ", fuse_every_frames);
  if (pixel_stride < 0 || pixel_stride > 64) throw error("guide.pixel_stride must be in [0, 64], got ", pixel_stride);
  if (!(fence_inset_m <= 1000) || std::isnan(fence_inset_m))
    throw error("guide.fence_inset_m must be at most 1000 m (< 0: no fence from the flight region), got ", fence_inset_m);
  if (!(map_height_m == 0 || (map_height_m >= search.band_below_m + search.band_above_m && map_height_m <= 100)))
    throw error("guide.map_height_m must be 0 (map.size_m's) or in [guide.band_below_m + guide.band_above_m = ",
                search.band_below_m + search.band_above_m, ", 100] m, got ", map_height_m);
  if (!(lookahead_m >= 0.5 && lookahead_m <= 50)) throw error("guide.lookahead_m must be in [0.5, 50] m, got ", lookahead_m);
  if (!(sight_clearance_m >= 0 && sight_clearance_m <= search.soft_clearance_m))
    throw error("guide.sight_clearance_m must be in [0, guide.soft_clearance_m = ", search.soft_clearance_m,
                "] m (the grid's clearance is known up to that), got ", sight_clearance_m);
  if (!(sight_min_m > 0 && sight_min_m <= lookahead_m))
    throw error("guide.sight_min_m must be in (0, guide.lookahead_m = ", lookahead_m, "] m, got ", sight_min_m);
  if (!(goal_distance_m >= 0 && goal_distance_m <= 1000))
    throw error("guide.goal_distance_m must be in [0, 1000] m, got ", goal_distance_m);
  if (!(search_interval_s >= 0 && search_interval_s <= 10))
    throw error("guide.search_interval_s must be in [0, 10] s, got ", search_interval_s);
  if (search_every_frames < 1 || search_every_frames > 1000)
    throw error("guide.search_every_frames must be in [1, 1000], got ", search_every_frames);
  if (!(stall_s > 0 && stall_s <= 600)) throw error("guide.stall_s must be in (0, 600] s, got ", stall_s);
  if (!(stall_progress_m > 0 && stall_progress_m <= 100))
    throw error("guide.stall_progress_m must be in (0, 100] m, got ", stall_progress_m);
  if (!(reroute_m > 0 && reroute_m <= 1000)) throw error("guide.reroute_m must be in (0, 1000] m, got ", reroute_m);
  if (!(escape_speed_mps > 0 && escape_speed_mps <= 20))
    throw error("guide.escape_speed_mps must be in (0, 20] m/s, got ", escape_speed_mps);
  if (!(escape_heading_deg > 0 && escape_heading_deg <= 180))
    throw error("guide.escape_heading_deg must be in (0, 180] deg, got ", escape_heading_deg);
  if (!(escape_max_s > 0 && escape_max_s <= 60)) throw error("guide.escape_max_s must be in (0, 60] s, got ", escape_max_s);
  if (!(escape_follow_m >= 0 && escape_follow_m <= 100))
    throw error("guide.escape_follow_m must be in [0, 100] m, got ", escape_follow_m);
  if (!(escape_follow_speed_mps > 0 && escape_follow_speed_mps <= 20))
    throw error("guide.escape_follow_speed_mps must be in (0, 20] m/s, got ", escape_follow_speed_mps);
  if (!(escape_follow_max_s > 0 && escape_follow_max_s <= 600))
    throw error("guide.escape_follow_max_s must be in (0, 600] s, got ", escape_follow_max_s);
  if (!(escape_clearance_m >= 0 && escape_clearance_m <= search.soft_clearance_m))
    throw error("guide.escape_clearance_m must be in [0, guide.soft_clearance_m = ", search.soft_clearance_m,
                "] m, got ", escape_clearance_m);
}

void GuideOptions::fence_to_region(const world::Aabb& region) {
  if (!search.fence.empty() || fence_inset_m < 0) return;
  const double d = fence_inset_m;
  if (!(region.max.x() - region.min.x() > 2 * d && region.max.y() - region.min.y() > 2 * d))
    throw error("guide.fence_inset_m (", d, " m) leaves nothing of the flight region [", region.min.x(), ", ",
                region.min.y(), "] - [", region.max.x(), ", ", region.max.y(), "]");
  search.fence = {region.min.x() + d, region.min.y() + d, region.max.x() - d, region.max.y() - d};
  search.validate();
}

GuideOptions read_guide_options(const Config& config) {
  GuideOptions o;
  GuideSearchOptions& s = o.search;
  SectionReader(config.section("guide"), config.source() + ": guide")
      .field("resolution_m", s.resolution_m)
      .field("band_below_m", s.band_below_m)
      .field("band_above_m", s.band_above_m)
      .field("unknown_cost", s.unknown_cost)
      .field("hard_clearance_m", s.hard_clearance_m)
      .field("soft_clearance_m", s.soft_clearance_m)
      .field("clearance_cost", s.clearance_cost)
      .field("blocked_cost", s.blocked_cost)
      .field("avoid_radius_m", s.avoid_radius_m)
      .field("avoid_cost", s.avoid_cost)
      .field("switch_cost", s.switch_cost)
      .field("fence", s.fence)
      .field("max_expansions", s.max_expansions)
      .field("pixel_stride", o.pixel_stride)
      .field("map_height_m", o.map_height_m)
      .field("fence_inset_m", o.fence_inset_m)
      .field("fuse_every_frames", o.fuse_every_frames)
      .field("fuse_beside", o.fuse_beside)
      .field("lookahead_m", o.lookahead_m)
      .field("sight_clearance_m", o.sight_clearance_m)
      .field("sight_min_m", o.sight_min_m)
      .field("goal_distance_m", o.goal_distance_m)
      .field("search_interval_s", o.search_interval_s)
      .field("search_every_frames", o.search_every_frames)
      .field("steer_yaw", o.steer_yaw)
      .field("escape", o.escape)
      .field("stall_s", o.stall_s)
      .field("stall_progress_m", o.stall_progress_m)
      .field("reroute_m", o.reroute_m)
      .field("escape_speed_mps", o.escape_speed_mps)
      .field("escape_heading_deg", o.escape_heading_deg)
      .field("escape_max_s", o.escape_max_s)
      .field("escape_follow_m", o.escape_follow_m)
      .field("escape_follow_speed_mps", o.escape_follow_speed_mps)
      .field("escape_follow_max_s", o.escape_follow_max_s)
      .field("escape_clearance_m", o.escape_clearance_m)
      .finish();
  o.validate();
  return o;
}

// One job at a time on a thread of its own: run() hands it over, wait() returns when it is done
// (rethrowing what it threw).

}  // namespace saga::plan
