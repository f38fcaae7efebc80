// What saga_node reads from topics, without a ROS master: depth images by encoding, byte order,
// size and stride against closed-form values, hostile sizes, and the NED change of axes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "saga/core/error.hpp"
#include "saga_ros/clock.hpp"
#include "saga_ros/frames.hpp"

namespace saga::ros_bridge {
namespace {

std::vector<std::uint8_t> bytes_of(const void* p, size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  return std::vector<std::uint8_t>(b, b + n);
}

TEST(DepthFromMessage, MillimetresAndMetresWithPaddingAndByteOrder) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> mm(0, 25000);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 160, h = 96, pad = trial % 3 * 8;
    const bool big = trial % 2 == 1;
    std::vector<std::uint16_t> truth(static_cast<size_t>(w) * h);
    for (auto& v : truth) v = static_cast<std::uint16_t>(mm(rng));
    const std::uint32_t step = static_cast<std::uint32_t>(w * 2 + pad);
    std::vector<std::uint8_t> data(static_cast<size_t>(step) * h, 0xAB);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        std::uint16_t x = truth[static_cast<size_t>(v) * w + u];
        if (big) x = static_cast<std::uint16_t>((x >> 8) | (x << 8));
        std::memcpy(&data[static_cast<size_t>(v) * step + 2 * u], &x, 2);
      }
    const DepthResult r = depth_from_message("16UC1", big, w, h, step, data.data(), data.size(), w, h, 20.0);
    ASSERT_TRUE(r.image) << r.error;
    for (size_t i = 0; i < truth.size(); ++i) {
      const double m = truth[i] * 1e-3;
      const float got = r.image->depth[i];
      if (truth[i] == 0 || m > 20.0) {
        EXPECT_FALSE(world::DepthImage::is_hit(got)) << i;  // 0 mm and beyond range: no return
      } else {
        EXPECT_FLOAT_EQ(got, static_cast<float>(m)) << i;
      }
    }
  }
  // 32FC1: NaN, inf, 0 and negative are no return.
  const float values[] = {1.5f, 0.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                          -2.0f, 19.99f, 20.01f, 0.3f};
  auto data = bytes_of(values, sizeof values);
  const DepthResult r = depth_from_message("32FC1", false, 4, 2, 16, data.data(), data.size(), 4, 2, 20.0);
  ASSERT_TRUE(r.image) << r.error;
  const bool hit[] = {true, false, false, false, false, true, false, true};
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(world::DepthImage::is_hit(r.image->depth[static_cast<size_t>(i)]), hit[i]) << i;
    if (hit[i]) EXPECT_FLOAT_EQ(r.image->depth[static_cast<size_t>(i)], values[i]);
  }
}

TEST(DepthFromMessage, RefusesOtherEncodingsSizesAndShortDataByName) {
  std::vector<std::uint8_t> data(160 * 96 * 4, 0);
  const auto refused = [&](const std::string& enc, std::uint32_t w, std::uint32_t h, std::uint32_t step, size_t size,
                           const std::string& text) {
    const DepthResult r = depth_from_message(enc, false, w, h, step, data.data(), size, 160, 96, 20.0);
    EXPECT_FALSE(r.image);
    EXPECT_NE(r.error.find(text), std::string::npos) << r.error;
  };
  refused("8UC1", 160, 96, 160, data.size(), "'8UC1'");
  refused("rgb8", 160, 96, 480, data.size(), "16UC1 (mm) or 32FC1 (m)");
  refused("32FC1", 320, 240, 1280, data.size(), "320x240");
  refused("32FC1", 160, 96, 100, data.size(), "row step 100");
  refused("16UC1", 160, 96, 320, 100, "holds 100 bytes");
  // Sizes that would overflow a 32-bit product are refused by the size check first.
  refused("32FC1", 4000000000u, 4000000000u, 4000000000u, data.size(), "4000000000x4000000000");
}

TEST(Frames, NedIsItsOwnInverseAndKeepsRotationsProper) {
  EXPECT_EQ(parse_world_convention("enu"), WorldConvention::kEnu);
  EXPECT_EQ(parse_world_convention("nwu"), WorldConvention::kNwu);
  EXPECT_EQ(parse_world_convention("ned"), WorldConvention::kNed);
  EXPECT_THROW(parse_world_convention("ENU!"), Error);
  const Mat3 C = axes_to_saga(WorldConvention::kNed);
  EXPECT_TRUE((C * C).isApprox(Mat3::Identity()));
  EXPECT_TRUE(axes_to_saga(WorldConvention::kEnu).isApprox(Mat3::Identity()));
  // A NED vehicle 10 m north, 2 m up (z = -2), heading east (yaw +90 deg about down): in saga's
  // frame it is 10 m along x, 2 m up, heading -90 deg about up (to the right of x).
  const Vec3 p = C * Vec3(10, 0, -2);
  EXPECT_TRUE(p.isApprox(Vec3(10, 0, 2)));
  const Mat3 R_ned = Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 R = C * R_ned * C;
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Vec3 nose = R.col(0);
  EXPECT_NEAR(std::atan2(nose.y(), nose.x()), -kPi / 2, 1e-12);
}

// The node's clock against ROS time that runs, steps back a little, and jumps back twice.
TEST(MonotonicClock, RunsOnThroughJumpsBackAndNamesThem) {
  MonotonicClock c;
  double back = -1;
  EXPECT_DOUBLE_EQ(c.seconds(1000.0, &back), 1000.0);
  EXPECT_EQ(back, 0.0);
  EXPECT_DOUBLE_EQ(c.seconds(1001.5, &back), 1001.5);
  EXPECT_DOUBLE_EQ(c.seconds(1001.4995, &back), 1001.4995);  // 0.5 ms back: jitter, not a jump
  EXPECT_EQ(back, 0.0);
  EXPECT_DOUBLE_EQ(c.seconds(500.0, &back), 1001.4995);  // the reset: the node's time stands
  EXPECT_DOUBLE_EQ(back, 501.4995);
  EXPECT_DOUBLE_EQ(c.seconds(500.25, &back), 1001.7495);  // and runs on at ROS time's pace
  EXPECT_EQ(back, 0.0);
  EXPECT_DOUBLE_EQ(c.seconds(0.25), 1001.7495);  // a second jump adds to the first
  EXPECT_DOUBLE_EQ(c.seconds(1.25), 1002.7495);
}

}  // namespace
}  // namespace saga::ros_bridge
