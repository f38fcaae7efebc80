#include "saga/world/generators.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"

namespace saga::world {

namespace {

// Spatial hash of placed centres for the minimum-spacing test.
class SpacingGrid {
 public:
  explicit SpacingGrid(double spacing) : cell_(std::max(spacing, 1e-3)) {}
  bool free(double x, double y, double spacing) const {
    const int ci = cell(x), cj = cell(y);
    const int reach = static_cast<int>(std::ceil(spacing / cell_));
    for (int j = cj - reach; j <= cj + reach; ++j) {
      for (int i = ci - reach; i <= ci + reach; ++i) {
        auto it = cells_.find(key(i, j));
        if (it == cells_.end()) continue;
        for (const auto& c : it->second)
          if (std::hypot(c[0] - x, c[1] - y) < spacing) return false;
      }
    }
    return true;
  }
  void add(double x, double y) { cells_[key(cell(x), cell(y))].push_back({x, y}); }

 private:
  int cell(double v) const { return static_cast<int>(std::floor(v / cell_)); }
  // Both cells' bits, unsigned: a left shift of a negative cell index is undefined.
  static std::uint64_t key(int i, int j) {
    return (std::uint64_t{static_cast<std::uint32_t>(i)} << 32) | static_cast<std::uint32_t>(j);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::array<double, 2>>> cells_;
};

void check_region(double x_min, double x_max, double y_min, double y_max, double z_max, const char* what) {
  if (!(x_max > x_min) || !(y_max > y_min) || !(z_max > 0.0))
    throw error(what, ": map region must have x_max > x_min, y_max > y_min and z_max > 0, got x [",
                x_min, ", ", x_max, "], y [", y_min, ", ", y_max, "], z_max ", z_max);
  constexpr double kMaxCoordinate = 10000.0;  // m: a local planner's map, and the spacing grid's int cells
  for (double v : {x_min, x_max, y_min, y_max, z_max})
    if (!(std::abs(v) <= kMaxCoordinate))
      throw error(what, ": map region bound ", v, " m is beyond +-", kMaxCoordinate, " m");
}

void check_range(double lo, double hi, const char* what) {
  if (!(lo > 0.0) || !(hi >= lo) || !std::isfinite(hi))
    throw error(what, " range must satisfy 0 < min <= max, got [", lo, ", ", hi, "]");
}

// Start and goal at the two ends of the map with seeded lateral offsets.
void place_start_goal(MapSpec& spec, Rng& rng, double start_x, double goal_x, double y_range, double z) {
  spec.start = Vec3(start_x, rng.uniform(-y_range, y_range), z);
  spec.goal = Vec3(goal_x, rng.uniform(-y_range, y_range), z);
  if (!spec.bounds.contains(spec.start) || !spec.bounds.contains(spec.goal))
    throw error("start ", spec.start.transpose(), " or goal ", spec.goal.transpose(),
                " lies outside the map region");
}

bool clear_of_endpoints(const MapSpec& spec, const Obstacle& o, double keep_out) {
  return signed_distance(o, spec.start) >= keep_out && signed_distance(o, spec.goal) >= keep_out;
}

// density x area as a count, refused by name beyond what a map of this project can hold (a
// density of 1e30 overflowed int, a wide surround band asked for millions of pillars).
int obstacle_count(double density, double area, const char* what, const char* which) {
  constexpr double kMaxObstacles = 100000;
  const double n = std::round(density * area);
  if (!(n >= 0.0 && n <= kMaxObstacles))
    throw error(what, ": density ", density, " /m^2 over ", area, " m^2 asks for ", n, " ", which, ", more than ",
                kMaxObstacles, " (lower the density, the region or surround_m)");
  return static_cast<int>(n);
}

// Random sequential placement of discs of diameter `spacing` cannot exceed the hexagonal packing.
void check_packing(int count, double area, double spacing, const char* what) {
  if (spacing <= 0.0) return;
  const double hex_cell = 0.5 * std::sqrt(3.0) * spacing * spacing;
  const double limit = area / hex_cell;
  if (count > limit)
    throw error(what, ": ", count, " centres at least ", spacing, " m apart cannot fit in ", area,
                " m^2 (at most about ", static_cast<int>(limit), " fit even in a hexagonal packing)");
}

void add_pillars(MapSpec& spec, Rng& rng, const PillarsConfig& c, const char* what) {
  check_range(c.diameter_min, c.diameter_max, "pillar diameter");
  check_range(c.height_min, c.height_max, "pillar height");
  if (!(c.density_per_m2 >= 0.0)) throw error(what, ": density_per_m2 must be >= 0, got ", c.density_per_m2);
  if (!(c.surround_m >= 0.0) || !std::isfinite(c.surround_m))
    throw error(what, ": surround_m must be >= 0, got ", c.surround_m);
  const double area = (c.x_max - c.x_min) * (c.y_max - c.y_min);
  const int count = obstacle_count(c.density_per_m2, area, what, "pillars");
  check_packing(count, area, c.min_center_spacing, what);
  SpacingGrid grid(c.min_center_spacing);
  // `n` pillars by rejection sampling over the region grown by `grow` m on every side; with
  // `grow` > 0 the region itself is left out (the band around it).
  const auto fill = [&](int n, double grow, long long attempts_per_pillar, const char* which) {
    const long long max_attempts = attempts_per_pillar * std::max(1, n);
    long long attempts = 0;
    for (int placed = 0; placed < n;) {
      if (++attempts > max_attempts)
        throw error(what, ": placed only ", placed, " of ", n, " pillars", which, " after ", max_attempts,
                    " attempts (min spacing ", c.min_center_spacing, " m, keep-out ", c.keep_out,
                    " m): lower the density or the spacing");
      const double x = rng.uniform(c.x_min - grow, c.x_max + grow), y = rng.uniform(c.y_min - grow, c.y_max + grow);
      const double r = 0.5 * rng.uniform(c.diameter_min, c.diameter_max);
      const double h = rng.uniform(c.height_min, c.height_max);
      if (grow > 0.0 && x >= c.x_min && x <= c.x_max && y >= c.y_min && y <= c.y_max) continue;
      Cylinder p{Vec3(x, y, 0.0), Vec3(x, y, h), r};
      if (!grid.free(x, y, c.min_center_spacing) || !clear_of_endpoints(spec, p, c.keep_out)) continue;
      grid.add(x, y);
      spec.obstacles.emplace_back(p);
      ++placed;
    }
  };
  const long long per_pillar = std::max(1, c.max_attempts_per_pillar);
  fill(count, 0.0, per_pillar, "");
  if (c.surround_m == 0.0) return;
  const double s = c.surround_m;
  const double band = (c.x_max - c.x_min + 2 * s) * (c.y_max - c.y_min + 2 * s) - area;
  // Four times the attempts: draws that land in the region are rejected.
  const int band_count = obstacle_count(c.density_per_m2, band, what, "pillars of the surrounding band");
  check_packing(band_count, band, c.min_center_spacing, what);
  fill(band_count, s, 4 * per_pillar, " of the surrounding band");
}

}  // namespace

MapSpec generate_pillars(const PillarsConfig& c, std::uint64_t seed) {
  check_region(c.x_min, c.x_max, c.y_min, c.y_max, c.z_max, "pillars");
  MapSpec spec;
  spec.generator = "pillars";
  spec.seed = seed;
  spec.bounds = {Vec3(c.x_min, c.y_min, 0.0), Vec3(c.x_max, c.y_max, c.z_max)};
  Rng rng(seed);
  place_start_goal(spec, rng, c.start_x, c.goal_x, c.start_goal_y_range, c.flight_z);
  add_pillars(spec, rng, c, "pillars");
  return spec;
}

MapSpec generate_forest(const ForestConfig& c, std::uint64_t seed) {
  check_region(c.x_min, c.x_max, c.y_min, c.y_max, c.z_max, "forest");
  check_range(c.radius_min, c.radius_max, "trunk radius");
  check_range(c.height_min, c.height_max, "trunk height");
  if (!(c.max_tilt_deg >= 0.0 && c.max_tilt_deg < 60.0))
    throw error("forest: max_tilt_deg must be in [0, 60), got ", c.max_tilt_deg);
  MapSpec spec;
  spec.generator = "forest";
  spec.seed = seed;
  spec.bounds = {Vec3(c.x_min, c.y_min, 0.0), Vec3(c.x_max, c.y_max, c.z_max)};
  Rng rng(seed);
  place_start_goal(spec, rng, c.start_x, c.goal_x, c.start_goal_y_range, c.flight_z);
  const double area = (c.x_max - c.x_min) * (c.y_max - c.y_min);
  const int count = obstacle_count(c.density_per_m2, area, "forest", "trunks");
  check_packing(count, area, c.min_center_spacing, "forest");
  SpacingGrid grid(c.min_center_spacing);
  const long long max_attempts = static_cast<long long>(std::max(1, c.max_attempts_per_tree)) * std::max(1, count);
  long long attempts = 0;
  int placed = 0;
  while (placed < count) {
    if (++attempts > max_attempts)
      throw error("forest: placed only ", placed, " of ", count, " trunks after ", max_attempts,
                  " attempts: lower the density or the spacing");
    const double x = rng.uniform(c.x_min, c.x_max), y = rng.uniform(c.y_min, c.y_max);
    const double r = rng.uniform(c.radius_min, c.radius_max);
    const double h = rng.uniform(c.height_min, c.height_max);
    const double tilt = deg2rad(rng.uniform(0.0, c.max_tilt_deg));
    const double heading = rng.uniform(0.0, 2.0 * kPi);
    // Sink the base so that the tilted bottom cap lies entirely below the ground.
    const Vec3 base(x, y, -r * std::sin(tilt) - 0.01);
    const Vec3 axis(std::sin(tilt) * std::cos(heading), std::sin(tilt) * std::sin(heading), std::cos(tilt));
    Cylinder trunk{base, base + h * axis, r};
    if (!grid.free(x, y, c.min_center_spacing) || !clear_of_endpoints(spec, trunk, c.keep_out)) continue;
    grid.add(x, y);
    spec.obstacles.emplace_back(trunk);
    ++placed;
  }
  return spec;
}

MapSpec generate_pillars_rings(const RingsConfig& c, std::uint64_t seed) {
  MapSpec spec = generate_pillars(c.pillars, seed);
  spec.generator = "pillars+rings";
  check_range(c.semi_axis_min, c.semi_axis_max, "ring semi-axis");
  if (!(c.tube_radius > 0.0)) throw error("rings: tube_radius must be > 0, got ", c.tube_radius);
  Rng rng(derive_seed(seed, 1));
  const auto& p = c.pillars;
  const double area = (p.x_max - p.x_min) * (p.y_max - p.y_min);
  const int count = obstacle_count(c.ring_density_per_m2, area, "rings", "rings");
  int placed = 0;
  long long attempts = 0;
  while (placed < count) {
    if (++attempts > 200LL * std::max(1, count))
      throw error("rings: placed only ", placed, " of ", count, " rings clear of start and goal");
    Ring ring;
    // One draw a statement, z, y, then x: the order GCC gave these once-unsequenced arguments,
    // so that every map made since is made again by either compiler.
    const double cz = rng.uniform(c.center_z_min, c.center_z_max);
    const double cy = rng.uniform(p.y_min, p.y_max);
    const double cx = rng.uniform(p.x_min, p.x_max);
    ring.center = Vec3(cx, cy, cz);
    ring.yaw_rad = rng.uniform(0.0, kPi);
    ring.semi_axis_h = rng.uniform(c.semi_axis_min, c.semi_axis_max);
    ring.semi_axis_v = rng.uniform(c.semi_axis_min, c.semi_axis_max);
    ring.tube_radius = c.tube_radius;
    if (!clear_of_endpoints(spec, ring, p.keep_out)) continue;
    spec.obstacles.emplace_back(ring);
    ++placed;
  }
  return spec;
}

namespace {

using Corners2 = std::array<Eigen::Vector2d, 4>;

Corners2 rect_corners(const Box& b) {
  const Eigen::Vector2d c(b.center.x(), b.center.y());
  const Eigen::Vector2d ex(std::cos(b.yaw_rad), std::sin(b.yaw_rad)), ey(-ex.y(), ex.x());
  const double hx = b.half_extent.x(), hy = b.half_extent.y();
  return {c + hx * ex + hy * ey, c - hx * ex + hy * ey, c - hx * ex - hy * ey, c + hx * ex - hy * ey};
}

double point_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + s * ab - p).norm();
}

bool separated(const Corners2& a, const Corners2& b) {
  for (const Corners2* poly : {&a, &b}) {
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d e = (*poly)[(k + 1) % 4] - (*poly)[k];
      const Eigen::Vector2d n(-e.y(), e.x());
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const auto& q : a) amin = std::min(amin, n.dot(q)), amax = std::max(amax, n.dot(q));
      for (const auto& q : b) bmin = std::min(bmin, n.dot(q)), bmax = std::max(bmax, n.dot(q));
      if (amax < bmin || bmax < amin) return true;
    }
  }
  return false;
}

// Exact distance between two rectangles in the x-y plane (0 when they overlap).
double rect_distance(const Box& a, const Box& b) {
  const Corners2 ca = rect_corners(a), cb = rect_corners(b);
  if (!separated(ca, cb)) return 0.0;
  double d = 1e300;
  for (int k = 0; k < 4; ++k) {
    for (int m = 0; m < 4; ++m) {
      d = std::min(d, point_segment(ca[k], cb[m], cb[(m + 1) % 4]));
      d = std::min(d, point_segment(cb[k], ca[m], ca[(m + 1) % 4]));
    }
  }
  return d;
}

}  // namespace

MapSpec generate_walls(const WallsConfig& c, std::uint64_t seed) {
  check_region(c.x_min, c.x_max, c.y_min, c.y_max, c.z_max, "walls");
  check_range(c.length_min, c.length_max, "wall length");
  check_range(c.height_min, c.height_max, "wall height");
  if (!(c.thickness > 0.0)) throw error("walls: thickness must be > 0, got ", c.thickness);
  if (c.count < 0) throw error("walls: count must be >= 0, got ", c.count);
  MapSpec spec;
  spec.generator = "walls";
  spec.seed = seed;
  spec.bounds = {Vec3(c.x_min, c.y_min, 0.0), Vec3(c.x_max, c.y_max, c.z_max)};
  Rng rng(seed);
  place_start_goal(spec, rng, c.start_x, c.goal_x, c.start_goal_y_range, c.flight_z);
  std::vector<Box> walls;
  long long attempts = 0;
  const long long max_attempts = static_cast<long long>(std::max(1, c.max_attempts_per_wall)) * std::max(1, c.count);
  while (static_cast<int>(walls.size()) < c.count) {
    if (++attempts > max_attempts)
      throw error("walls: placed only ", walls.size(), " of ", c.count, " walls at least ", c.min_spacing,
                  " m apart after ", max_attempts, " attempts: lower the count or the spacing");
    Box b;
    const double len = rng.uniform(c.length_min, c.length_max);
    const double h = rng.uniform(c.height_min, c.height_max);
    const double by = rng.uniform(c.y_min, c.y_max);  // y before x, as for the rings' centres
    const double bx = rng.uniform(c.x_min, c.x_max);
    b.center = Vec3(bx, by, 0.5 * h);
    b.yaw_rad = rng.uniform(0.0, kPi);
    b.half_extent = Vec3(0.5 * len, 0.5 * c.thickness, 0.5 * h);
    if (!clear_of_endpoints(spec, b, c.keep_out)) continue;
    bool ok = true;
    for (const auto& w : walls) ok = ok && rect_distance(w, b) >= c.min_spacing;
    if (!ok) continue;
    walls.push_back(b);
  }
  for (const auto& w : walls) spec.obstacles.emplace_back(w);
  return spec;
}

std::vector<std::string> generator_names() { return {"pillars", "forest", "pillars+rings", "walls"}; }

PillarsConfig read_pillars(const YAML::Node& node, const std::string& context) {
  PillarsConfig c;
  SectionReader(node, context)
      .field("x_min", c.x_min).field("x_max", c.x_max).field("y_min", c.y_min).field("y_max", c.y_max)
      .field("z_max", c.z_max).field("density_per_m2", c.density_per_m2)
      .field("diameter_min", c.diameter_min).field("diameter_max", c.diameter_max)
      .field("height_min", c.height_min).field("height_max", c.height_max)
      .field("min_center_spacing", c.min_center_spacing).field("keep_out", c.keep_out)
      .field("start_x", c.start_x).field("goal_x", c.goal_x)
      .field("start_goal_y_range", c.start_goal_y_range).field("flight_z", c.flight_z)
      .field("max_attempts_per_pillar", c.max_attempts_per_pillar)
      .field("surround_m", c.surround_m)
      .finish();
  return c;
}

ForestConfig read_forest(const YAML::Node& node, const std::string& context) {
  ForestConfig c;
  SectionReader(node, context)
      .field("x_min", c.x_min).field("x_max", c.x_max).field("y_min", c.y_min).field("y_max", c.y_max)
      .field("z_max", c.z_max).field("density_per_m2", c.density_per_m2)
      .field("radius_min", c.radius_min).field("radius_max", c.radius_max)
      .field("height_min", c.height_min).field("height_max", c.height_max)
      .field("max_tilt_deg", c.max_tilt_deg).field("min_center_spacing", c.min_center_spacing)
      .field("keep_out", c.keep_out).field("start_x", c.start_x).field("goal_x", c.goal_x)
      .field("start_goal_y_range", c.start_goal_y_range).field("flight_z", c.flight_z)
      .field("max_attempts_per_tree", c.max_attempts_per_tree)
      .finish();
  return c;
}

RingsConfig read_rings(const YAML::Node& node, const std::string& context) {
  RingsConfig c;
  YAML::Node pillars = node && node.IsMap() ? node["pillars"] : YAML::Node();
  c.pillars = read_pillars(pillars, context + ".pillars");
  SectionReader r(node, context);
  r.field("pillars", pillars)  // claimed; read above
      .field("ring_density_per_m2", c.ring_density_per_m2)
      .field("semi_axis_min", c.semi_axis_min).field("semi_axis_max", c.semi_axis_max)
      .field("tube_radius", c.tube_radius).field("center_z_min", c.center_z_min)
      .field("center_z_max", c.center_z_max)
      .finish();
  return c;
}

WallsConfig read_walls(const YAML::Node& node, const std::string& context) {
  WallsConfig c;
  SectionReader(node, context)
      .field("x_min", c.x_min).field("x_max", c.x_max).field("y_min", c.y_min).field("y_max", c.y_max)
      .field("z_max", c.z_max).field("count", c.count)
      .field("length_min", c.length_min).field("length_max", c.length_max)
      .field("thickness", c.thickness).field("height_min", c.height_min).field("height_max", c.height_max)
      .field("min_spacing", c.min_spacing).field("keep_out", c.keep_out)
      .field("start_x", c.start_x).field("goal_x", c.goal_x)
      .field("start_goal_y_range", c.start_goal_y_range).field("flight_z", c.flight_z)
      .field("max_attempts_per_wall", c.max_attempts_per_wall)
      .finish();
  return c;
}

MapSpec generate_map(const std::string& generator, const Config& config, std::uint64_t seed) {
  const std::string src = config.source() + ": ";
  if (generator == "pillars") return generate_pillars(read_pillars(config.section("pillars"), src + "pillars"), seed);
  if (generator == "forest") return generate_forest(read_forest(config.section("forest"), src + "forest"), seed);
  if (generator == "pillars+rings")
    return generate_pillars_rings(read_rings(config.section("rings"), src + "rings"), seed);
  if (generator == "walls") return generate_walls(read_walls(config.section("walls"), src + "walls"), seed);
  std::string names;
  for (const auto& n : generator_names()) names += (names.empty() ? "" : ", ") + n;
  throw error("unknown map generator '", generator, "' (expected one of: ", names, ")");
}

}  // namespace saga::world
