#include "saga/core/anchor_lattice.hpp"

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"

namespace saga {

void LatticeConfig::validate() const {
  if (rows < 1 || cols < 1) throw error("lattice rows x cols must be >= 1 x 1, got ", rows, " x ", cols);
  if (!(yaw_span_deg > 0.0 && yaw_span_deg < 360.0))
    throw error("lattice.yaw_span_deg must be in (0, 360), got ", yaw_span_deg);
  if (!(pitch_span_deg > 0.0 && pitch_span_deg < 180.0))
    throw error("lattice.pitch_span_deg must be in (0, 180), got ", pitch_span_deg);
  if (!(refine_yaw_deg >= 0.0) || !(refine_pitch_deg >= 0.0))
    throw error("lattice refinement ranges must be >= 0, got ", refine_yaw_deg, " and ", refine_pitch_deg);
  if (!(radius_m > 0.0) || !std::isfinite(radius_m))
    throw error("lattice.radius_m must be > 0, got ", radius_m);
}

Mat3 primitive_rotation(double yaw_rad, double pitch_rad) {
  return rot_z(yaw_rad) * rot_y(-pitch_rad);
}

AnchorLattice::AnchorLattice(const LatticeConfig& config) : config_(config) {
  config_.validate();
  anchors_.reserve(size());
  for (int i = 0; i < config_.rows; ++i) {
    for (int j = 0; j < config_.cols; ++j) {
      Anchor a;
      a.row = i;
      a.col = j;
      // Centred grid: row 0 is the highest pitch, col 0 the largest (leftmost) yaw.
      a.yaw_rad = (0.5 * (config_.cols - 1) - j) * yaw_spacing_rad();
      a.pitch_rad = (0.5 * (config_.rows - 1) - i) * pitch_spacing_rad();
      a.R_bp = primitive_rotation(a.yaw_rad, a.pitch_rad);
      anchors_.push_back(a);
    }
  }
}

const Anchor& AnchorLattice::anchor(int index) const {
  if (index < 0 || index >= size()) throw error("anchor index ", index, " outside [0, ", size(), ")");
  return anchors_[static_cast<size_t>(index)];
}

double AnchorLattice::yaw_spacing_rad() const { return deg2rad(config_.yaw_span_deg) / config_.cols; }
double AnchorLattice::pitch_spacing_rad() const { return deg2rad(config_.pitch_span_deg) / config_.rows; }

}  // namespace saga
