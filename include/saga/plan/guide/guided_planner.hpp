#pragma once
// Guidance from memory (`NAME+guide`): a wrapper that lets a one-horizon local planner find its
// way through clutter where the straight line to the goal runs into a dead end. Not part of the
// paper's method (SAGA steers towards the goal it is given); docs/guidance.md gives the design
// and what was measured.
//
// On every frame the depth image is fused into a local occupancy map (saga/mapping/
// occupancy_map.hpp, the classical planners' map, placed by the request's position_world and
// R_wb: odometry on a vehicle). At search_interval_s (on the request clock; every
// search_every_frames frames when the frames carry none) the map is projected over the flight
// height's band and searched for a route to the goal (saga/plan/search/guide_search.hpp): what
// the camera saw stays in the map while it is within the box, so a pocket once seen closed is
// routed around and not entered again. The base planner is then asked for the point `lookahead_m`
// ahead along the route (the carrot) in place of the goal, in the carrot's direction at
// goal_distance_m (the distance the networks were trained at); its answer comes back with that
// as PlanResult::steer_goal_body, so that the heading faces it (steer_yaw).
//
// Escape: every search notes the route's length to the goal. When it has not fallen by
// stall_progress_m below the best so far within stall_s (a route that grew as the camera saw more
// raises the best; one longer by reroute_m restarts the clock), or the vehicle moved less than
// stall_progress_m in stall_s, the flight is stalled (PlanResult::stall on that plan, counted in
// the episode record): the place joins the places the search avoids and the route is searched
// again at once, without preferring the old one. When the new carrot lies within
// escape_heading_deg of the camera's axis the base flies on to it; else the escape: the brake from
// the vehicle's state, asking to turn towards the carrot, until the vehicle is slower than
// escape_speed_mps and faces the carrot (or escape_max_s has passed).
//
// Without a route (the start walled in on the map, or the search's limit) the base gets the
// request's own goal. Planner::reset forgets the map, the route and the avoided places.
#include <memory>
#include <optional>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/quintic.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/plan/planner.hpp"
#include "saga/plan/search/guide_search.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/obstacles.hpp"

namespace saga::plan {

struct GuideOptions {
  GuideSearchOptions search;       // the route's grid and costs (guide.resolution_m ... max_expansions)
  // The guide's map is section map's but for this: every pixel_stride-th pixel of every
  // pixel_stride-th row is fused (0: map.pixel_stride). The route's 0.2 m grid needs fewer rays
  // than the classical planners' collision checks, and fusion is most of the guide's time.
  int pixel_stride = 4;
  // ...and its box this tall around the vehicle (0: map.size_m's height): the route needs only the
  // flight band, and a shorter box casts fewer cells and projects faster.
  double map_height_m = 0.0;
  int fuse_every_frames = 1;       // fuse every this-many-th frame only (1: every frame)
  // Fuse each frame on a thread of the guide's own while the base plans (a vehicle's map thread, as
  // Ego-planner's grid map fuses beside its planner): the step waits for the longer of the two, not
  // their sum. The route of a frame is then searched on the map of the frames before it; flights
  // stay deterministic (the frame's fusion ends before its plan returns).
  bool fuse_beside = true;
  double lookahead_m = 4.0;        // the carrot: this far along the route from the vehicle...
  // ...or nearer, the farthest point along it (down to sight_min_m) that the straight line from the
  // vehicle reaches keeping sight_clearance_m from every obstacle cell of the last search's grid
  // (or the vehicle's own clearance, when less): the bearing then leads round a near pillar the
  // route bends about, not through it to the route's far side. 0: the carrot at lookahead_m always.
  double sight_clearance_m = 0.0;
  double sight_min_m = 1.0;
  // The base is asked for the carrot's direction at this distance (or the route's remaining
  // length, when shorter): a lattice network trained on goals about this far off slows down
  // for a nearer one (its goal input is g / max(|g|, model.goal_scale_m)).
  double goal_distance_m = 10.0;
  double search_interval_s = 0.2;  // a new route this often (request clock)
  int search_every_frames = 6;     // frames without a clock: a new route every this many
  bool steer_yaw = true;           // the heading faces the carrot (false: the goal, as without the guide)
  bool escape = true;              // detect stalls and escape them
  double stall_s = 5.0;            // no progress for this long: a stall
  double stall_progress_m = 1.0;   // progress: the route this much shorter, or the vehicle this far moved
  double reroute_m = 2.0;          // a route this much longer than the best so far: the clock restarts
  double escape_speed_mps = 0.3;   // the escape ends once slower than this...
  double escape_heading_deg = 25;  // ...and facing the carrot within this
  double escape_max_s = 3.0;       // or after this long
  // Then the vehicle follows the route itself for escape_follow_m (or escape_follow_max_s): each
  // frame a quintic to the route's point 2 m on (1 m when that one is not clear), arriving along
  // it at escape_follow_speed_mps, flown only where every sample keeps escape_clearance_m from the
  // obstacles of the map (or the vehicle's own clearance, when less); else the base flies on.
  // A lattice whose every clear candidate is a short one (a wall of pillars across the carrot's
  // bearing with a gap narrower than its anchors) hovers at a stall; the route leads through.
  // 0: no following.
  double escape_follow_m = 0.0;
  double escape_follow_speed_mps = 1.0;
  double escape_follow_max_s = 6.0;
  double escape_clearance_m = 0.4;

  // Where the flight has a region it must keep to (saga eval, saga demo and the Python package's
  // evaluate and FlightEnv: the map's bounds and episode.map_margin_m, beyond which a flight ends
  // as left_map) and no fence is given, the route keeps this far inside that region (< 0: it is
  // not fenced). See fence_to_region.
  double fence_inset_m = -1.0;

  void validate() const;  // throws saga::Error naming the bad field (as guide.KEY)
  // The fence `region` (world, metres) gives: its x, y shrunk by fence_inset_m, when search.fence
  // is empty and fence_inset_m >= 0; else unchanged.
  void fence_to_region(const world::Aabb& region);
};

GuideOptions read_guide_options(const Config& config);  // section `guide`, validated

class GuidedPlanner : public Planner {
 public:
  // `map`: the local map's configuration (section map; guide.pixel_stride replaces its stride);
  // `camera`: that of the depth frames;
  // `flight_limits`: the flight's, for the escape's brake.
  GuidedPlanner(std::unique_ptr<Planner> base, const GuideOptions& options, const mapping::OccupancyConfig& map,
                const world::CameraConfig& camera, const MotionLimits& flight_limits);
  PlanResult plan(const PlanRequest& request) override;
  // BASE[+oracle]+guide[+check]: the grammar's order, whichever way the wrappers nest.
  std::string name() const override;
  void reset() override;

  const mapping::OccupancyMap& map() const { return map_; }
  // The current route (world x, y, the goal last); empty before the first search or without one.
  const std::vector<Vec2>& route() const { return route_; }
  const std::vector<Vec2>& avoided() const { return avoid_; }
  // The last frame's carrot (world), nullopt without a route.
  const std::optional<Vec3>& carrot_world() const { return carrot_world_; }
  bool escaping() const { return escape_since_.has_value() || follow_since_.has_value(); }

 private:
  // A new route_ (empty when none), preferring the current one when `keep_to_route`.
  void search(const Vec3& position, const Vec3& goal, bool keep_to_route);
  // The carrot from `position` (world) along route_, its height between the vehicle's and the
  // goal's, and the route's length from the vehicle to the goal; nullopt without a route.
  struct Carrot {
    Vec3 point;
    double remaining_m;
  };
  // Where on route_ the vehicle is nearest (segment, fraction along it).
  struct RoutePlace {
    size_t segment = 0;
    double along = 0.0;
  };
  RoutePlace nearest_on_route(const Vec2& p) const;
  // The point `ahead` metres on along route_ from `place`, and the route's direction there;
  // nullopt when the route ends first.
  struct RoutePoint {
    Vec2 point, tangent;
  };
  std::optional<RoutePoint> point_ahead(const RoutePlace& place, double ahead) const;
  // The escape's next stretch along the route (body frame), or nullopt when no stretch is clear.
  std::optional<Quintic> follow_route(const PlanRequest& r) const;
  std::optional<Carrot> carrot(const Vec3& position, const Vec3& goal) const;
  // Whether the straight line from a to b keeps `clearance` from the obstacles of grid_ (cells
  // off the grid count as free).
  bool in_sight(const Vec2& a, const Vec2& b, double clearance) const;
  bool stalled(double t, const Vec3& position);  // the progress rules, on a search's frame
  // This frame into map_ (moved to the vehicle first), on the calling thread.
  void fuse_frame(const PlanRequest& r);

  class FuseWorker;  // guide.fuse_beside's thread
  struct FuseWorkerDeleter {
    void operator()(FuseWorker* w) const;
  };

  std::unique_ptr<Planner> base_;
  GuideOptions options_;
  mapping::OccupancyConfig map_config_;
  world::CameraConfig camera_;
  MotionLimits limits_;
  mapping::OccupancyMap map_;
  std::vector<Vec2> route_;   // world x, y
  GuideGrid grid_;            // the last search's
  std::optional<Vec3> carrot_world_;
  double route_length_m_ = 0.0;
  std::vector<Vec2> avoid_;   // where stalls were
  int frames_since_search_ = 0;
  long frames_ = 0;  // since the start or the last reset
  double last_search_s_ = -1e300;
  // Progress: the best route length and when it was reached; where the vehicle was when.
  double best_length_m_ = 0.0;
  double best_since_s_ = 0.0;
  bool tracking_ = false;
  std::vector<std::pair<double, Vec3>> positions_;  // (time, position) at searches, the last stall_s
  std::optional<double> escape_since_;
  std::optional<double> follow_since_;  // following the route after an escape, since then
  double follow_travel_m_ = 0.0;
  Vec3 follow_last_ = Vec3::Zero();
  std::unique_ptr<FuseWorker, FuseWorkerDeleter> worker_;  // made at the first frame fused beside
};

}  // namespace saga::plan
