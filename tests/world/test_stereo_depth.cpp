// The stereo depth model against closed forms (the shadow band, the z^2 noise, the grazing limit)
// and brute force, over seeded random images.
#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/core/types.hpp"
#include "saga/world/stereo_depth.hpp"
#include "support/error_message.hpp"

namespace saga::world {
namespace {

using saga::testing::error_message;

DepthImage flat(const CameraIntrinsics& k, float z) {
  DepthImage img;
  img.width = k.width;
  img.height = k.height;
  img.depth.assign(static_cast<size_t>(k.width) * k.height, z);
  return img;
}

// Only the part a test looks at: everything random off.
StereoDepthConfig quiet() {
  StereoDepthConfig c;
  c.enabled = true;
  c.subpixel_px = 0;
  c.dropout_probability = 0;
  c.hole_probability = 0;
  c.false_near_probability = 0;
  c.quantum_m = 0;
  c.cutoff_m = 100;
  return c;
}

TEST(StereoDepth, TheShadowIsTheBandLeftOfANearEdgeThatTheSecondImagerCannotSee) {
  const CameraIntrinsics k;  // fx = 80 px
  const double B = 0.05, fb = k.fx() * B;
  // A near strip (z_n) over columns [60, 90) in front of a wall (z_f): the band left of it is
  // floor(fB (1/z_n - 1/z_f)) columns wide; nothing else is in the shadow.
  for (const auto& [zn, zf] : {std::pair{1.0, 5.0}, {0.5, 8.0}, {2.0, 3.0}}) {
    DepthImage img = flat(k, static_cast<float>(zf));
    for (int v = 0; v < k.height; ++v)
      for (int u = 60; u < 90; ++u) img.depth[static_cast<size_t>(v) * k.width + u] = static_cast<float>(zn);
    const std::vector<bool> s = stereo_shadow(img, k.fx(), B);
    const int band = static_cast<int>(std::floor(fb * (1 / zn - 1 / zf)));
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u)
        ASSERT_EQ(s[static_cast<size_t>(v) * k.width + u], u >= 60 - band && u < 60) << zn << " " << zf << " u " << u;
  }
  // Brute force over random rows: shadowed exactly when some pixel to the right lands left of it.
  Rng rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    DepthImage img = flat(k, 1.0f);
    for (float& z : img.depth) z = rng.bernoulli(0.05) ? DepthImage::kNoHit : static_cast<float>(rng.uniform(0.3, 12.0));
    const std::vector<bool> s = stereo_shadow(img, k.fx(), B);
    for (int v = 0; v < k.height; v += 7)
      for (int u = 0; u < k.width; ++u) {
        const float z = img.at(u, v);
        bool hidden = false;
        for (int w = u + 1; DepthImage::is_hit(z) && w < k.width; ++w)
          hidden |= DepthImage::is_hit(img.at(w, v)) && w - fb / img.at(w, v) < u - fb / z;
        ASSERT_EQ(s[static_cast<size_t>(v) * k.width + u], hidden) << "row " << v << " column " << u;
      }
  }
}

TEST(StereoDepth, NoiseGrowsWithTheSquareOfDepthAsTheDisparityErrorSays) {
  const CameraIntrinsics k;
  StereoDepthConfig c = quiet();
  c.subpixel_px = 0.08;
  c.shadow = false;
  Rng rng(3);
  for (const double z : {1.0, 2.0, 4.0, 6.0}) {
    DepthImage img = flat(k, static_cast<float>(z));
    apply_stereo_errors(c, k, img, rng);
    double sum = 0, sq = 0;
    for (const float d : img.depth) sum += d, sq += (d - z) * (d - z);
    const double n = static_cast<double>(img.depth.size()), sigma = z * z * 0.08 / (80.0 * 0.05);
    EXPECT_NEAR(stereo_depth_sigma(c, k.fx(), z), sigma, 1e-12);
    EXPECT_NEAR(sum / n, z, 4 * sigma / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sq / n), sigma, 0.05 * sigma) << "z = " << z;  // 15,360 pixels: ~0.6% standard error
  }
  // 2 m: 80 mm, the figure of the D435 model at our 80 px focal length.
  EXPECT_NEAR(stereo_depth_sigma(c, k.fx(), 2.0), 0.08, 1e-12);
}

TEST(StereoDepth, RangeLimitsDropoutsHolesAndSpecklesAtTheirRates) {
  const CameraIntrinsics k;
  StereoDepthConfig c = quiet();
  c.shadow = false;
  c.cutoff_m = 10;
  Rng rng(11);
  const auto holes = [&](double z, const StereoDepthConfig& cfg) {
    DepthImage img = flat(k, static_cast<float>(z));
    apply_stereo_errors(cfg, k, img, rng);
    int n = 0;
    for (const float d : img.depth) n += !DepthImage::is_hit(d);
    return static_cast<double>(n) / static_cast<double>(img.depth.size());
  };
  EXPECT_EQ(holes(0.15, c), 1.0);  // inside the minimum range
  EXPECT_EQ(holes(12.0, c), 1.0);  // past the cutoff
  EXPECT_EQ(holes(3.0, c), 0.0);
  c.dropout_probability = 0.2;
  EXPECT_EQ(holes(3.9, c), 0.0);                 // before the dropouts start
  EXPECT_NEAR(holes(6.0, c), 0.1, 0.01);         // halfway up the ramp: 0.2 / 2
  EXPECT_NEAR(holes(9.0, c), 0.2, 0.015);        // past its top
  c.dropout_probability = 0;
  c.hole_probability = 0.01;
  EXPECT_NEAR(holes(3.0, c), 0.01, 0.003);
  // Speckles: a few pixels read nearer than the surface, never beyond it nor inside the minimum range.
  c.hole_probability = 0;
  c.false_near_probability = 0.003;
  DepthImage img = flat(k, 5.0f);
  int near = 0, total = 0;
  for (int frame = 0; frame < 10; ++frame) {
    DepthImage f = img;
    apply_stereo_errors(c, k, f, rng);
    for (const float d : f.depth) {
      ASSERT_TRUE(DepthImage::is_hit(d));
      ASSERT_GE(d, c.min_range_m);
      ASSERT_LE(d, 5.0f);
      near += d < 5.0f;
      ++total;
    }
  }
  EXPECT_NEAR(static_cast<double>(near) / total, 0.003, 0.0008);
}

TEST(StereoDepth, SurfacesSeenPastTheGrazingLimitHaveNoDepth) {
  const CameraIntrinsics k;
  // A plane n . P = 4 in the optical frame, tilted about the optical y axis by theta: at pixel
  // (u, v), z = 4 / (n . r) with r = ((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1), and the
  // incidence angle is acos(|n . r| / |r|).
  for (const double theta_deg : {40.0, 70.0, 78.0, 84.0}) {
    const double th = deg2rad(theta_deg);
    const Vec3 n(std::sin(th), 0.0, std::cos(th));
    DepthImage img = flat(k, 1.0f);
    std::vector<double> incidence(img.depth.size());
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Vec3 r((u + 0.5 - k.cx()) / k.fx(), (v + 0.5 - k.cy()) / k.fy(), 1.0);
        const size_t i = static_cast<size_t>(v) * k.width + u;
        const double nr = n.dot(r);
        img.depth[i] = nr > 1e-6 && 4.0 / nr < 1000 ? static_cast<float>(4.0 / nr) : DepthImage::kNoHit;
        incidence[i] = std::acos(std::abs(nr) / r.norm()) * 180.0 / kPi;
      }
    const std::vector<bool> g = grazing_pixels(img, k, 75.0);
    int checked = 0, grazing = 0;
    for (int v = 1; v + 1 < k.height; ++v)
      for (int u = 1; u + 1 < k.width; ++u) {
        const size_t i = static_cast<size_t>(v) * k.width + u;
        if (!DepthImage::is_hit(img.depth[i]) || std::abs(incidence[i] - 75.0) < 0.5) continue;
        // Pixels whose neighbours differ by more than 30% count as an edge and are kept.
        if (incidence[i] > 86.0) continue;
        ASSERT_EQ(g[i], incidence[i] > 75.0) << theta_deg << " deg at (" << u << ", " << v << "), incidence " << incidence[i];
        ++checked;
        grazing += g[i];
      }
    EXPECT_GT(checked, 1000);
    EXPECT_GT(grazing, theta_deg > 80 ? 1000 : 0);  // the field of view reaches 45 deg off the axis
  }
}

TEST(StereoDepth, SeededQuantisedAndCheckedOnTheWayIn) {
  const CameraIntrinsics k;
  StereoDepthConfig c;
  c.enabled = true;
  Rng rng(1);
  DepthImage img = flat(k, 1.0f);
  for (float& z : img.depth) z = static_cast<float>(rng.uniform(0.1, 12.0));
  DepthImage a = img, b = img, other = img;
  Rng ra(5), rb(5), ro(6);
  apply_stereo_errors(c, k, a, ra);
  apply_stereo_errors(c, k, b, rb);
  apply_stereo_errors(c, k, other, ro);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_NE(a.depth, other.depth);
  for (const float d : a.depth)
    if (DepthImage::is_hit(d)) ASSERT_NEAR(d * 1000.0, std::round(d * 1000.0), 1e-3);  // whole millimetres

  DepthImage wrong = flat(CameraIntrinsics{}, 2.0f);
  wrong.width = 80;
  EXPECT_EQ(error_message([&] { apply_stereo_errors(c, k, wrong, rng); }),
            "stereo depth: the image is 80 x 96, the camera's 160 x 96");
  c.min_range_m = std::nan("");
  EXPECT_NE(error_message([&] { c.validate(); }).find("camera.stereo.min_range_m must be in [0, 10] m, got nan"),
            std::string::npos);
  c = {};
  c.dropout_full_m = 3;
  EXPECT_NE(error_message([&] { c.validate(); }).find("dropout_start_m (4) must be below dropout_full_m (3)"), std::string::npos);
}

}  // namespace
}  // namespace saga::world
