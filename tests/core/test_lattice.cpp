#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/error.hpp"
#include "saga/core/random.hpp"

namespace saga {
namespace {

TEST(AnchorLattice, DefaultAnglesAndOrderFollowTheImage) {
  const AnchorLattice lattice;
  ASSERT_EQ(lattice.size(), 15);
  const double yaw[5] = {36, 18, 0, -18, -36};
  const double pitch[3] = {20, 0, -20};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 5; ++j) {
      const Anchor& a = lattice.anchor(i * 5 + j);
      EXPECT_EQ(&a, &lattice.anchor(i, j));
      EXPECT_EQ(a.row, i);
      EXPECT_EQ(a.col, j);
      EXPECT_NEAR(rad2deg(a.yaw_rad), yaw[j], 1e-12);
      EXPECT_NEAR(rad2deg(a.pitch_rad), pitch[i], 1e-12);
    }
  }
  EXPECT_THROW(lattice.anchor(15), Error);
  EXPECT_THROW(lattice.anchor(-1), Error);
}

TEST(AnchorLattice, PrimitiveRotationPointsAlongTheAnchor) {
  const AnchorLattice lattice;
  for (const Anchor& a : lattice.anchors()) {
    const Vec3 expected(std::cos(a.pitch_rad) * std::cos(a.yaw_rad), std::cos(a.pitch_rad) * std::sin(a.yaw_rad),
                        std::sin(a.pitch_rad));
    EXPECT_LT((a.R_bp * Vec3::UnitX() - expected).norm(), 1e-12);
    EXPECT_LT((a.R_bp.transpose() * a.R_bp - Mat3::Identity()).norm(), 1e-12);
    EXPECT_NEAR(a.R_bp.determinant(), 1.0, 1e-12);
    // Primitive y stays horizontal (yaw then pitch, no roll).
    EXPECT_NEAR((a.R_bp * Vec3::UnitY()).z(), 0.0, 1e-12);
  }
}

TEST(AnchorLattice, RejectsBadConfig) {
  LatticeConfig c;
  c.rows = 0;
  EXPECT_THROW(AnchorLattice{c}, Error);
  c = {};
  c.radius_m = -1;
  EXPECT_THROW(AnchorLattice{c}, Error);
  c = {};
  c.yaw_span_deg = std::nan("");
  EXPECT_THROW(AnchorLattice{c}, Error);
}

TEST(Decode, MatchesThePaperFormula) {
  const AnchorLattice lattice;
  const MotionLimits limits;
  const Anchor& a = lattice.anchor(0, 1);  // yaw +18, pitch +20
  AnchorOutput u;
  u << 0.5, -0.25, 0.2, 0.1, -0.3, 0.4, -0.5, 0.6, 0.7;
  const State s = decode_anchor(a, u, lattice.config(), limits);
  const double yaw = deg2rad(18 + 0.5 * 15), pitch = deg2rad(20 - 0.25 * 15), r = 1.2 * 5.0;
  EXPECT_LT((s.position - r * Vec3(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch))).norm(), 1e-12);
  EXPECT_LT((s.velocity - a.R_bp * Vec3(0.6, -1.8, 2.4)).norm(), 1e-12);
  EXPECT_LT((s.acceleration - a.R_bp * Vec3(-3.0, 3.6, 4.2)).norm(), 1e-12);
}

TEST(Decode, ZeroOutputIsTheAnchorAtRadiusR) {
  const AnchorLattice lattice;
  for (const Anchor& a : lattice.anchors()) {
    const State s = decode_anchor(a, AnchorOutput::Zero(), lattice.config(), {});
    EXPECT_LT((s.position - 5.0 * (a.R_bp * Vec3::UnitX())).norm(), 1e-12);
    EXPECT_EQ(s.velocity.norm(), 0.0);
  }
}

TEST(Decode, RoundTripsThroughEncode) {
  const AnchorLattice lattice;
  Rng rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    const Anchor& a = lattice.anchor(static_cast<int>(rng.below(15)));
    AnchorOutput u;
    for (int k = 0; k < 9; ++k) u(k) = rng.uniform(-1, 1);
    u(2) = rng.uniform(-0.99, 1.0);
    MotionLimits limits{rng.uniform(1, 8), rng.uniform(1, 8)};
    const State s = decode_anchor(a, u, lattice.config(), limits);
    const AnchorOutput back = encode_anchor(a, s, lattice.config(), limits);
    EXPECT_LT((back - u).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Decode, EncodeRejectsUnreachableStates) {
  const AnchorLattice lattice;
  State s;
  s.position = Vec3(0, 0, 0);
  EXPECT_THROW(encode_anchor(lattice.anchor(0), s, lattice.config(), {}), Error);
  s.position = Vec3(-5, 0, 0);  // behind the vehicle
  EXPECT_THROW(encode_anchor(lattice.anchor(7), s, lattice.config(), {}), Error);
  s.position = Vec3(5, 0, 0);
  s.velocity = Vec3(100, 0, 0);
  EXPECT_THROW(encode_anchor(lattice.anchor(7), s, lattice.config(), {}), Error);
}

TEST(Decode, HorizonAndSpeedScaling) {
  const LatticeConfig lattice;
  const MotionLimits limits;
  EXPECT_NEAR(horizon_s(lattice, limits), 2.0 * 5.0 / 6.0, 1e-15);
  const MotionLimits half = limits.scaled(0.5);
  EXPECT_NEAR(half.max_speed_mps, 3.0, 1e-15);
  EXPECT_NEAR(half.max_accel_mps2, 1.5, 1e-15);
  EXPECT_NEAR(horizon_s(lattice, half), 2.0 * horizon_s(lattice, limits), 1e-12);
  EXPECT_THROW(limits.scaled(0.0), Error);
  EXPECT_THROW((MotionLimits{-1, 1}.validate()), Error);
}

}  // namespace
}  // namespace saga
