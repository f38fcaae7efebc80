#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"
#include "support/error_message.hpp"

namespace saga::world {
namespace {

MapSpec empty_map(bool ground) {
  MapSpec m;
  m.bounds = {Vec3(-30, -30, 0), Vec3(30, 30, 10)};
  m.ground = ground;
  return m;
}

TEST(DepthCamera, DefaultIntrinsics) {
  const CameraIntrinsics k;
  EXPECT_NEAR(k.fx(), 80.0, 1e-12);
  EXPECT_EQ(k.cx(), 80.0);
  EXPECT_EQ(k.cy(), 48.0);
  CameraConfig bad;
  bad.intrinsics.width = 0;
  EXPECT_THROW(DepthCamera{bad}, Error);
  bad = {};
  bad.max_range_m = std::nan("");
  EXPECT_THROW(DepthCamera{bad}, Error);
}

TEST(DepthCamera, FrontoParallelWallHasConstantZDepth) {
  MapSpec m = empty_map(false);
  m.obstacles.emplace_back(Box{Vec3(5.15, 0, 2), Vec3(0.15, 20, 20), 0.0});  // face at x = 5
  const GeometricWorld w(m);
  Pose pose;
  pose.position = Vec3(0, 0, 2);
  const DepthImage img = DepthCamera().render(w, pose);
  for (float d : img.depth) EXPECT_NEAR(d, 5.0, 1e-5);
  // Beyond the range every pixel says "no hit".
  m.obstacles[0] = Box{Vec3(25.15, 0, 2), Vec3(0.15, 40, 40), 0.0};
  const DepthImage far = DepthCamera().render(GeometricWorld(m), pose);
  for (float d : far.depth) EXPECT_FALSE(DepthImage::is_hit(d));
}

TEST(DepthCamera, PillarAheadAndOcclusion) {
  MapSpec m = empty_map(false);
  m.obstacles.emplace_back(Cylinder{Vec3(6, 0, 0), Vec3(6, 0, 8), 0.5});
  m.obstacles.emplace_back(Cylinder{Vec3(10, 0, 0), Vec3(10, 0, 8), 1.5});  // behind, wider
  const GeometricWorld w(m);
  Pose pose;
  pose.position = Vec3(0, 0, 2);
  const DepthCamera cam;
  const DepthImage img = cam.render(w, pose);
  const PinholeView view = cam.view(pose);
  for (int u = 0; u < img.width; ++u) {
    const Vec3 d = view.direction(u, 48);
    // Analytic ray-circle hit of the near pillar (z-depth = ray parameter for this direction).
    auto circle = [&](double cx, double r) -> double {
      const double A = d.x() * d.x() + d.y() * d.y(), B = -2 * cx * d.x(), C = cx * cx - r * r;
      const double disc = B * B - 4 * A * C;
      return disc < 0 ? 1e9 : (-B - std::sqrt(disc)) / (2 * A);
    };
    const double expected = std::min(circle(6, 0.5), circle(10, 1.5));
    if (expected < 1e8) {
      EXPECT_NEAR(img.at(u, 48), expected, 1e-4) << "column " << u;
    } else {
      EXPECT_FALSE(DepthImage::is_hit(img.at(u, 48))) << "column " << u;
    }
  }
  EXPECT_NEAR(img.at(79, 48), 5.5, 0.01);  // the near pillar occludes the far one
}

TEST(DepthCamera, GroundPlaneDepthUnderAnyAttitudeAndCameraPitch) {
  const GeometricWorld w(empty_map(true));
  Rng rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    CameraConfig cc;
    cc.pitch_deg = rng.uniform(-30, 30);
    const DepthCamera cam(cc);
    Pose pose;
    pose.position = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.5, 4));
    pose.yaw_rad = rng.uniform(-3, 3);
    pose.pitch_rad = rng.uniform(-0.6, 0.6);
    pose.roll_rad = rng.uniform(-0.6, 0.6);
    const DepthImage img = cam.render(w, pose);
    const Mat3 R_wo = world_from_body(pose) * body_from_optical(deg2rad(cc.pitch_deg));
    for (int v = 0; v < img.height; v += 7)
      for (int u = 0; u < img.width; u += 7) {
        const Vec3 d = R_wo * Vec3((u + 0.5 - 80) / 80.0, (v + 0.5 - 48) / 80.0, 1.0);
        const double t = d.z() < 0 ? -pose.position.z() / d.z() : 1e9;
        if (t < 20.0) {
          EXPECT_NEAR(img.at(u, v), t, 1e-5 * t);
        } else {
          EXPECT_FALSE(DepthImage::is_hit(img.at(u, v)));
        }
      }
  }
}

TEST(DepthCamera, SeededNoiseModel) {
  MapSpec m = empty_map(false);
  m.obstacles.emplace_back(Box{Vec3(10.5, 0, 2), Vec3(0.5, 30, 30), 0.0});  // face at x = 10
  const GeometricWorld w(m);
  CameraConfig cc;
  cc.noise.enabled = true;
  cc.noise.dropout_probability = 0.05;
  const DepthCamera cam(cc);
  Pose pose;
  pose.position = Vec3(0, 0, 2);
  Rng a(1), b(1), c(2);
  const DepthImage ia = cam.render(w, pose, &a), ib = cam.render(w, pose, &b), ic = cam.render(w, pose, &c);
  EXPECT_EQ(ia.depth, ib.depth);
  EXPECT_NE(ia.depth, ic.depth);
  int dropped = 0;
  double sum = 0, sum2 = 0;
  int n = 0;
  for (float d : ia.depth) {
    if (!DepthImage::is_hit(d)) {
      ++dropped;
      continue;
    }
    sum += d - 10.0;
    sum2 += (d - 10.0) * (d - 10.0);
    ++n;
  }
  const double N = static_cast<double>(ia.depth.size());
  EXPECT_NEAR(dropped / N, 0.05, 4 * std::sqrt(0.05 * 0.95 / N));
  const double sigma = 0.005 + 0.001 * 100;  // at 10 m
  EXPECT_NEAR(sum / n, 0.0, 4 * sigma / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), sigma, 0.05 * sigma);
}

TEST(DepthImageFiles, MillimetrePngRoundTripAndBadFiles) {
  const std::filesystem::path dir = saga::testing::temp_dir("camera");
  DepthImage img;
  img.width = 4;
  img.height = 2;
  img.depth = {0.5f, 1.2345f, 19.999f, DepthImage::kNoHit, 3.0f, 0.0011f, 7.77f, 65.0f};
  write_depth_png_mm(img, (dir / "d.png").string());
  const DepthImage back = read_depth_png_mm((dir / "d.png").string());
  ASSERT_EQ(back.width, 4);
  for (size_t k = 0; k < img.depth.size(); ++k) {
    if (DepthImage::is_hit(img.depth[k]) && img.depth[k] < 65.535f) {
      EXPECT_NEAR(back.depth[k], img.depth[k], 0.0005f);
    } else if (!DepthImage::is_hit(img.depth[k])) {
      EXPECT_FALSE(DepthImage::is_hit(back.depth[k]));
    }
  }
  cv::imwrite((dir / "rgb.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  try {
    read_depth_png_mm((dir / "rgb.png").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit"), std::string::npos);
  }
  EXPECT_THROW(read_depth_png_mm((dir / "none.png").string()), Error);
  EXPECT_THROW(write_depth_png_mm(img, "/nonexistent_dir/d.png"), Error);
}

TEST(TopView, LegendRowsLieBelowTheMapAndCoverNothing) {
  const std::filesystem::path dir = saga::testing::temp_dir("top_view");
  MapSpec m = empty_map(false);
  m.start = Vec3(-25, -25, 1.5);
  m.goal = Vec3(25, 25, 1.5);
  // Pillars in the bottom-right corner, where the legend used to be drawn.
  for (int k = 0; k < 5; ++k) m.obstacles.emplace_back(Cylinder{Vec3(27 - k, -28, 0), Vec3(27 - k, -28, 10), 0.4});
  TopViewOptions plain;
  plain.paths = {{Vec3(-25, -25, 1.5), Vec3(28, -29, 1.5)}, {Vec3(-25, -25, 1.5), Vec3(25, 25, 1.5)}};
  plain.path_colours = {Eigen::Vector3i(0, 0, 255), Eigen::Vector3i(0, 255, 0)};
  TopViewOptions labelled = plain;
  labelled.path_labels = {"first (collision)", "second (success)"};
  write_top_view(m, (dir / "plain.png").string(), plain);
  write_top_view(m, (dir / "labelled.png").string(), labelled);
  const cv::Mat a = cv::imread((dir / "plain.png").string()), b = cv::imread((dir / "labelled.png").string());
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(a.cols, b.cols);
  EXPECT_EQ(b.rows, a.rows + 2 * 16);  // one row per entry
  const int map_bottom = 40 + 60 * 10;  // margin + 60 m at 10 px/m
  const cv::Rect map_area(0, 0, a.cols, map_bottom + 1);
  EXPECT_EQ(cv::norm(a(map_area), b(map_area), cv::NORM_INF), 0.0);
  const cv::Rect legend(0, map_bottom + 1, b.cols, 2 * 16 + 10);
  EXPECT_GT(cv::norm(b(legend), cv::Mat(legend.size(), CV_8UC3, cv::Scalar(255, 255, 255)), cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace saga::world

namespace saga::world {
namespace {

// A PNG header that claims a huge image is refused before decoding; other files by name.
TEST(DepthPng, HugeHeadersAndForeignFilesAreRefusedByName) {
  DepthImage small;
  small.width = 4;
  small.height = 3;
  small.depth.assign(12, 2.5f);
  std::string png = encode_depth_png_mm(small);
  EXPECT_EQ(decode_depth_png_mm(png.data(), png.size(), "ok").width, 4);
  std::string huge = png;
  huge[16] = 0x00, huge[17] = 0x01, huge[18] = 0x86, huge[19] = static_cast<char>(0xa0);  // width 100000
  EXPECT_NE(saga::testing::error_message([&] { decode_depth_png_mm(huge.data(), huge.size(), "huge.png"); })
                .find("huge.png: a 100000 x 3 image is out of range"),
            std::string::npos);
  const std::string text = "P2\n4 3\n255\n";
  EXPECT_NE(saga::testing::error_message([&] { decode_depth_png_mm(text.data(), text.size(), "x.pgm"); })
                .find("x.pgm: not a PNG file"),
            std::string::npos);
  const std::string cut = png.substr(0, png.size() / 2);
  EXPECT_NE(saga::testing::error_message([&] { decode_depth_png_mm(cut.data(), cut.size(), "cut.png"); })
                .find("cut.png"),
            std::string::npos);
}

}  // namespace
}  // namespace saga::world
