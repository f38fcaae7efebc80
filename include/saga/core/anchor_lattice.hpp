#pragma once
// The fixed lattice of motion anchors (paper: "Anchor-based Planning Space").
// Cell (row i, col j) follows the image: row 0 is the top (highest pitch), col 0 the left
// (highest yaw, since body y points left). Tokens are the grid flattened row-major.
#include <vector>

#include "saga/core/types.hpp"

namespace saga {

struct LatticeConfig {
  int rows = 3;                       // pitch levels
  int cols = 5;                       // yaw levels
  double yaw_span_deg = 90.0;         // horizontal field covered; spacing = span / cols (18 deg)
  double pitch_span_deg = 60.0;       // vertical field covered; spacing = span / rows (20 deg)
  double refine_yaw_deg = 15.0;       // +- range of the predicted yaw refinement
  double refine_pitch_deg = 15.0;     // +- range of the predicted pitch refinement
  double radius_m = 5.0;              // R: the radial output spans r in [0, 2R]

  void validate() const;  // throws saga::Error on a non-positive size or span
};

struct Anchor {
  int row = 0;
  int col = 0;
  double yaw_rad = 0.0;    // alpha_i, positive to the left
  double pitch_rad = 0.0;  // beta_i, positive up
  Mat3 R_bp = Mat3::Identity();  // body-from-primitive rotation Rz(yaw) * Ry(-pitch)
};

class AnchorLattice {
 public:
  explicit AnchorLattice(const LatticeConfig& config = {});

  int rows() const { return config_.rows; }
  int cols() const { return config_.cols; }
  int size() const { return config_.rows * config_.cols; }
  const LatticeConfig& config() const { return config_; }

  // Anchor by token index (row-major) or by cell.
  const Anchor& anchor(int index) const;
  const Anchor& anchor(int row, int col) const { return anchor(row * config_.cols + col); }
  const std::vector<Anchor>& anchors() const { return anchors_; }

  double yaw_spacing_rad() const;
  double pitch_spacing_rad() const;

 private:
  LatticeConfig config_;
  std::vector<Anchor> anchors_;
};

// Body-from-primitive rotation of a direction (yaw left positive, pitch up positive).
Mat3 primitive_rotation(double yaw_rad, double pitch_rad);

}  // namespace saga
