#pragma once
// Queries of the classical planners' local map that the replanning shell and the optimisers
// share.
#include <optional>

#include "saga/core/bspline.hpp"
#include "saga/core/types.hpp"
#include "saga/mapping/occupancy_map.hpp"

namespace saga::plan {

// The first time in [from, to] at which `b` passes a blocked cell of `map`: samples at most half
// a cell apart at the spline's largest per-axis speed bound, at least `min_samples` intervals;
// samples within `exempt_radius_m` of `exempt_centre` are not checked (a start inside an
// obstacle's inflation may leave it).
std::optional<double> first_blocked(const mapping::OccupancyMap& map, const UniformBspline& b, double from, double to,
                                    int min_samples = 1, const Vec3& exempt_centre = Vec3::Zero(),
                                    double exempt_radius_m = 0.0);

}  // namespace saga::plan
