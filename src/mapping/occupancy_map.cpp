#include "saga/mapping/occupancy_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"

namespace saga::mapping {

namespace {

float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

int floor_div(int a, int n) { return a >= 0 ? a / n : -((-a + n - 1) / n); }
int wrap(int a, int n) { return a - floor_div(a, n) * n; }

}  // namespace

void OccupancyConfig::validate() const {
  const auto probability = [](double p, const char* key) {
    if (!(p > 0.0 && p < 1.0)) throw error("map.", key, " must be in (0, 1), got ", p);
  };
  if (!(resolution_m >= 0.01 && resolution_m <= 10.0))
    throw error("map.resolution_m must be in [0.01, 10], got ", resolution_m);
  for (int k = 0; k < 3; ++k)
    if (!(size_m(k) >= resolution_m && size_m(k) <= 1000.0))
      throw error("map.size_m must be between the resolution and 1000 m on every axis, got ", size_m.transpose());
  const double cells = (size_m.array() / resolution_m).ceil().prod();
  if (cells > 1.0e8) throw error("map.size_m at map.resolution_m gives ", cells, " cells, more than 1e8");
  probability(p_hit, "p_hit");
  probability(p_miss, "p_miss");
  probability(p_min, "p_min");
  probability(p_max, "p_max");
  probability(p_occupied, "p_occupied");
  if (!(p_hit > 0.5 && p_miss < 0.5)) throw error("map.p_hit must be > 0.5 and map.p_miss < 0.5");
  if (!(p_min < p_occupied && p_occupied <= p_max))
    throw error("map: p_min < p_occupied <= p_max is needed, got ", p_min, ", ", p_occupied, ", ", p_max);
  if (!(max_ray_m > 0 && std::isfinite(max_ray_m))) throw error("map.max_ray_m must be > 0, got ", max_ray_m);
  if (!(depth_min_m >= 0 && depth_max_m > depth_min_m && std::isfinite(depth_max_m)))
    throw error("map: 0 <= depth_min_m < depth_max_m is needed, got ", depth_min_m, " and ", depth_max_m);
  if (pixel_stride < 1 || pixel_stride > 64) throw error("map.pixel_stride must be in [1, 64], got ", pixel_stride);
  if (!(inflation_m >= 0 && inflation_m <= 15 * resolution_m))
    throw error("map.inflation_m must be in [0, 15 x map.resolution_m], got ", inflation_m);
}

OccupancyConfig read_occupancy_config(const Config& config) {
  OccupancyConfig c;
  std::vector<double> size{c.size_m.x(), c.size_m.y(), c.size_m.z()};
  SectionReader(config.section("map"), config.source() + ": map")
      .field("resolution_m", c.resolution_m)
      .field("size_m", size)
      .field("p_hit", c.p_hit)
      .field("p_miss", c.p_miss)
      .field("p_min", c.p_min)
      .field("p_max", c.p_max)
      .field("p_occupied", c.p_occupied)
      .field("max_ray_m", c.max_ray_m)
      .field("depth_min_m", c.depth_min_m)
      .field("depth_max_m", c.depth_max_m)
      .field("pixel_stride", c.pixel_stride)
      .field("inflation_m", c.inflation_m)
      .finish();
  if (size.size() != 3) throw error(config.source(), ": map.size_m must list 3 lengths (x, y, z), got ", size.size());
  c.size_m = Vec3(size[0], size[1], size[2]);
  c.validate();
  return c;
}

OccupancyMap::OccupancyMap(const OccupancyConfig& config) : config_(config) {
  config_.validate();
  for (int k = 0; k < 3; ++k) n_(k) = static_cast<int>(std::ceil(config_.size_m(k) / config_.resolution_m - 1e-9));
  l_hit_ = logit(config_.p_hit);
  l_miss_ = logit(config_.p_miss);
  l_min_ = logit(config_.p_min);
  l_max_ = logit(config_.p_max);
  l_occ_ = logit(config_.p_occupied);
  inflation_cells_ = static_cast<int>(std::ceil(config_.inflation_m / config_.resolution_m - 1e-9));
  const size_t cells = static_cast<size_t>(n_.x()) * n_.y() * n_.z();
  log_odds_.assign(cells, kUnknownLogOdds);
  inflated_.assign(cells, 0);
  hit_bits_.assign((cells + 63) / 64, 0);
  miss_bits_.assign((cells + 63) / 64, 0);
  words_ = (n_.z() + 63) / 64;
  const size_t columns = static_cast<size_t>(n_.x()) * n_.y();
  known_bits_.assign(columns * words_, 0);
  occupied_bits_.assign(columns * words_, 0);
  lo_ = -n_ / 2;
}

void OccupancyMap::mark(size_t i, float l) {
  const size_t column = i / static_cast<size_t>(n_.z());
  const int z = static_cast<int>(i - column * static_cast<size_t>(n_.z()));
  const size_t word = column * words_ + static_cast<size_t>(z / 64);
  const std::uint64_t bit = std::uint64_t{1} << (z % 64);
  known_bits_[word] = l != kUnknownLogOdds ? known_bits_[word] | bit : known_bits_[word] & ~bit;
  occupied_bits_[word] = l >= l_occ_ ? occupied_bits_[word] | bit : occupied_bits_[word] & ~bit;
}

Cell OccupancyMap::cell_of(const Vec3& p) const {
  const Vec3 g = (p / config_.resolution_m).array().floor();
  const double lim = 1 << 30;  // far beyond any box: every such point is outside
  return Cell(static_cast<int>(std::clamp(g.x(), -lim, lim)), static_cast<int>(std::clamp(g.y(), -lim, lim)),
              static_cast<int>(std::clamp(g.z(), -lim, lim)));
}

Vec3 OccupancyMap::centre_of(const Cell& c) const { return (c.cast<double>().array() + 0.5) * config_.resolution_m; }

bool OccupancyMap::in_box(const Cell& c) const {
  return (c.array() >= lo_.array()).all() && (c.array() < (lo_ + n_).array()).all();
}

world::Aabb OccupancyMap::box() const {
  return {lo_.cast<double>() * config_.resolution_m, (lo_ + n_).cast<double>() * config_.resolution_m};
}

size_t OccupancyMap::index(const Cell& c) const {
  return (static_cast<size_t>(wrap(c.x(), n_.x())) * n_.y() + wrap(c.y(), n_.y())) * n_.z() + wrap(c.z(), n_.z());
}

void OccupancyMap::inflate(const Cell& centre, int change) {
  const Cell a = (centre - Cell::Constant(inflation_cells_)).cwiseMax(lo_);
  const Cell b = (centre + Cell::Constant(inflation_cells_)).cwiseMin(lo_ + n_ - Cell::Ones());
  Cell c;
  for (c.x() = a.x(); c.x() <= b.x(); ++c.x())
    for (c.y() = a.y(); c.y() <= b.y(); ++c.y())
      for (c.z() = a.z(); c.z() <= b.z(); ++c.z()) {
        std::uint16_t& n = inflated_[index(c)];
        n = static_cast<std::uint16_t>(change > 0 ? n + 1 : (n > 0 ? n - 1 : 0));
      }
}

void OccupancyMap::move_to(const Vec3& position) {
  if (!position.allFinite()) throw error("occupancy map: the vehicle position must be finite, got ", position.transpose());
  const Cell target = cell_of(position) - n_ / 2;
  for (int axis = 0; axis < 3; ++axis) {
    const int shift = target(axis) - lo_(axis);
    if (shift == 0) continue;
    // The slabs of this axis that leave the box: all of it when the shift is a box or more.
    const int leaving = std::min(std::abs(shift), n_(axis));
    const int first = shift > 0 ? lo_(axis) : lo_(axis) + n_(axis) - leaving;
    // Walk each leaving slab in ring order (no division per cell): the ring coordinate w of
    // axis a belongs to the cell lo_(a) + ((w - wrap(lo_(a))) mod n(a)).
    const Eigen::Vector3i w0(wrap(lo_.x(), n_.x()), wrap(lo_.y(), n_.y()), wrap(lo_.z(), n_.z()));
    const auto cell_at = [&](const Eigen::Vector3i& w) {
      Cell c;
      for (int k = 0; k < 3; ++k) c(k) = lo_(k) + (w(k) - w0(k) + n_(k)) % n_(k);
      return c;
    };
    for (int s = first; s < first + leaving; ++s) {
      Eigen::Vector3i lo_w = Eigen::Vector3i::Zero(), hi_w = n_;
      lo_w(axis) = wrap(s, n_(axis));
      hi_w(axis) = lo_w(axis) + 1;
      Eigen::Vector3i w;
      for (w.x() = lo_w.x(); w.x() < hi_w.x(); ++w.x())
        for (w.y() = lo_w.y(); w.y() < hi_w.y(); ++w.y()) {
          const size_t row = (static_cast<size_t>(w.x()) * n_.y() + w.y()) * n_.z();
          for (w.z() = lo_w.z(); w.z() < hi_w.z(); ++w.z()) {
            const size_t k = row + w.z();
            if (log_odds_[k] >= l_occ_) inflate(cell_at(w), -1);  // its inflation leaves with it
            log_odds_[k] = kUnknownLogOdds;
            inflated_[k] = 0;
          }
          // The column's bits of the cells just forgotten.
          const size_t column = static_cast<size_t>(w.x()) * n_.y() + w.y();
          for (int z = lo_w.z(); z < hi_w.z(); ++z) {
            const std::uint64_t bit = std::uint64_t{1} << (z % 64);
            known_bits_[column * words_ + z / 64] &= ~bit;
            occupied_bits_[column * words_ + z / 64] &= ~bit;
          }
        }
    }
    lo_(axis) = target(axis);
  }
}

void OccupancyMap::visit(const Cell& c, size_t i, bool hit) {
  const std::uint64_t bit = std::uint64_t{1} << (i % 64);
  std::uint64_t& h = hit_bits_[i / 64];
  std::uint64_t& m = miss_bits_[i / 64];
  if (((h | m) & bit) == 0) {
    touched_.push_back(static_cast<std::uint32_t>(i));
    touched_cells_.push_back(c);
  }
  (hit ? h : m) |= bit;
}

void OccupancyMap::cast(const Vec3& camera, const Cell& camera_cell, const world::Aabb& b, const Vec3& point,
                        bool surface) {
  // From the point back towards the camera (Ego-planner's order), clipped to the box (slab
  // method), cell by cell (Amanatides and Woo). The first cell is the hit when the ray ends on a
  // surface inside the box; the walk stops at a cell this frame already walked through: from
  // there to the camera the rays share their cells, and a cell takes one miss a frame.
  const Vec3 d = camera - point;
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d(k)) < 1e-12) {
      if (point(k) < b.min(k) || point(k) >= b.max(k)) return;
      continue;
    }
    double ta = (b.min(k) - point(k)) / d(k), tb = (b.max(k) - point(k)) / d(k);
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;
  const double res = config_.resolution_m;
  Cell c = cell_of(point + t0 * d);
  int step[3];
  double t_max[3], t_delta[3];
  for (int k = 0; k < 3; ++k) {
    c(k) = std::clamp(c(k), lo_(k), lo_(k) + n_(k) - 1);
    step[k] = d(k) > 0 ? 1 : (d(k) < 0 ? -1 : 0);
    if (step[k] == 0) {
      t_max[k] = t_delta[k] = std::numeric_limits<double>::infinity();
      continue;
    }
    const double boundary = (c(k) + (step[k] > 0 ? 1 : 0)) * res;
    t_max[k] = (boundary - point(k)) / d(k);
    t_delta[k] = res / std::abs(d(k));
  }
  // The ring coordinates of c, stepped with it (no division per cell).
  int w[3] = {wrap(c.x(), n_.x()), wrap(c.y(), n_.y()), wrap(c.z(), n_.z())};
  const Cell hi = lo_ + n_;
  bool first = true;
  for (int s = 0, max_steps = n_.sum() + 3; s < max_steps; ++s) {
    if (c.x() < lo_.x() || c.y() < lo_.y() || c.z() < lo_.z() || c.x() >= hi.x() || c.y() >= hi.y() || c.z() >= hi.z())
      break;
    const size_t i = (static_cast<size_t>(w[0]) * n_.y() + w[1]) * n_.z() + w[2];
    if (first && surface && t0 == 0.0) {
      visit(c, i, true);
    } else {
      if (miss_bits_[i / 64] & (std::uint64_t{1} << (i % 64))) break;  // walked through already this frame
      visit(c, i, false);
    }
    first = false;
    if (c == camera_cell) break;
    const int k = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    if (t_max[k] > t1 + 1e-9) break;
    c(k) += step[k];
    w[k] += step[k];
    if (w[k] == n_(k)) w[k] = 0;
    if (w[k] < 0) w[k] = n_(k) - 1;
    t_max[k] += t_delta[k];
  }
}

int OccupancyMap::fuse(const world::DepthImage& depth, const world::CameraConfig& camera, const Pose& body_pose) {
  return fuse(depth, world::DepthCamera(camera).view(body_pose));
}

int OccupancyMap::fuse(const world::DepthImage& depth, const world::PinholeView& view) {
  if (depth.width != view.width || depth.height != view.height ||
      depth.depth.size() != static_cast<size_t>(depth.width) * depth.height)
    throw error("occupancy map: depth image is ", depth.width, "x", depth.height, ", the camera makes ", view.width,
                "x", view.height);
  if (!view.origin.allFinite() || !view.R_wo.allFinite()) throw error("occupancy map: the camera pose must be finite");
  const Vec3& o = view.origin;
  const world::Aabb box_m = box();  // the same for every ray of the frame
  const Cell camera_cell = cell_of(o);
  int rays = 0;
  for (int v = 0; v < view.height; v += config_.pixel_stride)
    for (int u = 0; u < view.width; u += config_.pixel_stride) {
      float d = depth.at(u, v);
      if (std::isnan(d) || d < config_.depth_min_m) continue;  // bad or too near: no ray
      bool surface = world::DepthImage::is_hit(d) && d <= config_.depth_max_m;
      if (!surface) d = static_cast<float>(config_.depth_max_m + 0.1);  // no return: free up to the ray's end
      Vec3 p = o + view.R_wo * Vec3(d * (u + 0.5 - view.cx) / view.fx, d * (v + 0.5 - view.cy) / view.fy, d);
      const double length = (p - o).norm();
      if (length > config_.max_ray_m) {
        p = o + (p - o) * (config_.max_ray_m / length);
        surface = false;
      }
      cast(o, camera_cell, box_m, p, surface);
      ++rays;
    }
  // One update per touched cell: a hit when it had at least as many hits as misses (any hit: it
  // took one miss at most). A cell that
  // becomes occupied (or stops being) adds (or takes) one to the inflation count of its cube.
  for (size_t t = 0; t < touched_.size(); ++t) {
    const size_t i = touched_[t];
    float& l = log_odds_[i];
    const bool was = l >= l_occ_, was_known = l != kUnknownLogOdds;
    const float base = was_known ? l : l_min_;
    const std::uint64_t bit = std::uint64_t{1} << (i % 64);
    const bool hit = (hit_bits_[i / 64] & bit) != 0;
    l = std::clamp(base + (hit ? l_hit_ : l_miss_), l_min_, l_max_);
    hit_bits_[i / 64] &= ~bit;
    miss_bits_[i / 64] &= ~bit;
    const bool is = l >= l_occ_;
    if (is != was || !was_known) mark(i, l);
    if (is != was) inflate(touched_cells_[t], is ? 1 : -1);
  }
  touched_.clear();
  touched_cells_.clear();
  return rays;
}

void OccupancyMap::set(const Cell& c, Occupancy o) {
  if (!in_box(c)) throw error("occupancy map: cell (", c.transpose(), ") is outside the box");
  float& l = log_odds_[index(c)];
  const bool was = l >= l_occ_;
  l = o == Occupancy::kOccupied ? l_max_ : o == Occupancy::kFree ? l_min_ : kUnknownLogOdds;
  mark(index(c), l);
  const bool is = l >= l_occ_;
  if (is != was) inflate(c, is ? 1 : -1);
}

float OccupancyMap::log_odds(const Cell& c) const { return in_box(c) ? log_odds_[index(c)] : kUnknownLogOdds; }

void OccupancyMap::project_band(int z0, int z1, std::vector<unsigned char>& occupied,
                                std::vector<unsigned char>& known) const {
  const size_t columns = static_cast<size_t>(n_.x()) * static_cast<size_t>(n_.y());
  occupied.assign(columns, 0);
  known.assign(columns, 0);
  z0 = std::max(z0, lo_.z());
  z1 = std::min(z1, lo_.z() + n_.z() - 1);
  if (z0 > z1) return;
  // The band's ring z bits (one run, or two where it wraps), tested per column against the
  // column's known and occupied bits: a few words a column, not its floats.
  const int wz = wrap(z0, n_.z()), len = z1 - z0 + 1;
  std::vector<std::uint64_t> band(static_cast<size_t>(words_), 0);
  for (int j = 0; j < len; ++j) {
    const int z = wz + j < n_.z() ? wz + j : wz + j - n_.z();
    band[static_cast<size_t>(z / 64)] |= std::uint64_t{1} << (z % 64);
  }
  const size_t words = static_cast<size_t>(words_);
  int wx = wrap(lo_.x(), n_.x());
  for (int x = 0; x < n_.x(); ++x, wx = wx + 1 == n_.x() ? 0 : wx + 1) {
    int wy = wrap(lo_.y(), n_.y());
    for (int y = 0; y < n_.y(); ++y, wy = wy + 1 == n_.y() ? 0 : wy + 1) {
      const size_t column = (static_cast<size_t>(wx) * n_.y() + wy) * words;
      std::uint64_t o = 0, k = 0;
      for (size_t j = 0; j < words; ++j) {
        o |= occupied_bits_[column + j] & band[j];
        k |= known_bits_[column + j] & band[j];
      }
      const size_t i = static_cast<size_t>(x) * n_.y() + y;
      occupied[i] = o != 0;
      known[i] = k != 0;
    }
  }
}

bool OccupancyMap::occupied(const Cell& c) const { return in_box(c) && log_odds_[index(c)] >= l_occ_; }

bool OccupancyMap::blocked(const Cell& c) const { return in_box(c) && inflated_[index(c)] != 0; }

bool OccupancyMap::blocked(const Vec3& p) const { return p.allFinite() && blocked(cell_of(p)); }

Occupancy OccupancyMap::occupancy(const Vec3& p) const {
  if (!p.allFinite()) return Occupancy::kUnknown;
  const float l = log_odds(cell_of(p));
  if (l == kUnknownLogOdds) return Occupancy::kUnknown;
  return l >= l_occ_ ? Occupancy::kOccupied : Occupancy::kFree;
}

}  // namespace saga::mapping
