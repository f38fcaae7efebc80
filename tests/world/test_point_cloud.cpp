#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/point_cloud_io.hpp"
#include "saga/world/point_cloud_world.hpp"
#include "support/error_message.hpp"

namespace saga::world {
namespace {

using saga::testing::temp_dir;

PointCloud random_cloud(std::uint64_t seed, int n) {
  Rng rng(seed);
  PointCloud c;
  for (int i = 0; i < n; ++i)
    c.emplace_back(static_cast<float>(rng.uniform(-5, 5)), static_cast<float>(rng.uniform(-5, 5)),
                   static_cast<float>(rng.uniform(0, 3)));
  return c;
}

std::string error_of(const std::string& path) {
  try {
    read_point_cloud(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(PointCloudIo, RoundTripsEveryEncoding) {
  const std::string dir = temp_dir();
  const PointCloud cloud = random_cloud(1, 500);
  write_pcd(cloud, dir + "/a.pcd", PcdEncoding::kAscii);
  write_pcd(cloud, dir + "/b.pcd", PcdEncoding::kBinary);
  write_ply(cloud, dir + "/a.ply", PlyEncoding::kAscii);
  write_ply(cloud, dir + "/b.ply", PlyEncoding::kBinaryLittleEndian);
  write_ply(cloud, dir + "/c.ply", PlyEncoding::kBinaryBigEndian);
  for (const char* f : {"a.pcd", "b.pcd", "a.ply", "b.ply", "c.ply"}) {
    const PointCloud back = read_point_cloud(dir + "/" + f);
    ASSERT_EQ(back.size(), cloud.size()) << f;
    for (size_t i = 0; i < cloud.size(); ++i) EXPECT_EQ(back[i], cloud[i]) << f;
  }
}

TEST(PointCloudIo, ReadsExtraFieldsNaNsAndCompressedData) {
  const std::string dir = temp_dir();
  std::ofstream(dir + "/extra.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
                                       "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                       "POINTS 3\nDATA ascii\n1 2 3 9\nnan nan nan 0\n4 5 6 7\n";
  const PointCloud extra = read_pcd(dir + "/extra.pcd");
  ASSERT_EQ(extra.size(), 2u);
  EXPECT_EQ(extra[1], Eigen::Vector3f(4, 5, 6));

  // binary_compressed: column-major x x x x | y y y y | z z z z, LZF with one back-reference.
  const float xs[4] = {1.5f, 1.5f, 1.5f, 1.5f}, ys[4] = {0, 1, 2, 3}, zs[4] = {4, 5, 6, 7};
  std::string raw(48, '\0');
  std::memcpy(&raw[0], xs, 16);
  std::memcpy(&raw[16], ys, 16);
  std::memcpy(&raw[32], zs, 16);
  std::string lzf;
  lzf += static_cast<char>(3);  // literal run of 4 bytes
  lzf.append(raw, 0, 4);
  lzf += static_cast<char>((7 << 5) | 0);  // back-reference: length 12 = 7 + 3 + 2, offset 4
  lzf += static_cast<char>(3);
  lzf += static_cast<char>(3);
  lzf += static_cast<char>(31);  // literal run of 32 bytes
  lzf.append(raw, 16, 32);
  std::string file = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\n"
                     "POINTS 4\nDATA binary_compressed\n";
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(lzf.size()), 48};
  file.append(reinterpret_cast<const char*>(sizes), 8);
  file += lzf;
  std::ofstream(dir + "/c.pcd", std::ios::binary) << file;
  const PointCloud c = read_pcd(dir + "/c.pcd");
  ASSERT_EQ(c.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(c[i], Eigen::Vector3f(1.5f, ys[i], zs[i]));

  // PLY with colour properties and a face element after the vertices.
  std::ofstream(dir + "/mesh.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nproperty uchar red\nelement face 1\n"
                                      "property list uchar int vertex_indices\nend_header\n"
                                      "0 0 0 255\n1 0 0 255\n0 1 2 255\n3 0 1 2\n";
  const PointCloud mesh = read_ply(dir + "/mesh.ply");
  ASSERT_EQ(mesh.size(), 3u);
  EXPECT_EQ(mesh[2], Eigen::Vector3f(0, 1, 2));
}

TEST(PointCloudIo, MalformedAndTruncatedFilesNameTheProblem) {
  const std::string dir = temp_dir();
  const PointCloud cloud = random_cloud(2, 100);
  write_pcd(cloud, dir + "/full.pcd", PcdEncoding::kBinary);
  std::ifstream in(dir + "/full.pcd", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.pcd", std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  EXPECT_NE(error_of(dir + "/cut.pcd").find("truncated"), std::string::npos);
  EXPECT_NE(error_of(dir + "/cut.pcd").find("cut.pcd"), std::string::npos);
  write_pcd(cloud, dir + "/full_a.pcd", PcdEncoding::kAscii);
  std::ifstream ina(dir + "/full_a.pcd");
  const std::string text((std::istreambuf_iterator<char>(ina)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut_a.pcd") << text.substr(0, text.size() / 2);
  EXPECT_NE(error_of(dir + "/cut_a.pcd"), "<no error>");
  std::ofstream(dir + "/nox.pcd") << "FIELDS a y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_NE(error_of(dir + "/nox.pcd").find("no field 'x'"), std::string::npos);
  std::ofstream(dir + "/noend.ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n";
  EXPECT_NE(error_of(dir + "/noend.ply").find("end_header"), std::string::npos);
  write_ply(cloud, dir + "/full.ply", PlyEncoding::kBinaryLittleEndian);
  std::ifstream inp(dir + "/full.ply", std::ios::binary);
  const std::string ply((std::istreambuf_iterator<char>(inp)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.ply", std::ios::binary) << ply.substr(0, ply.size() - 7);
  EXPECT_NE(error_of(dir + "/cut.ply").find("truncated"), std::string::npos);
  std::ofstream(dir + "/notply.ply") << "hello\n";
  EXPECT_NE(error_of(dir + "/notply.ply").find("'ply'"), std::string::npos);
  EXPECT_NE(error_of(dir + "/missing.pcd").find("cannot be opened"), std::string::npos);
}

TEST(PointCloudIo, HeadersWhoseSizesLieAreRefusedByName) {
  const std::string dir = temp_dir();
  const auto pcd = [&](const std::string& name, const std::string& header, const std::string& data) {
    std::ofstream(dir + "/" + name, std::ios::binary) << header << data;
    return error_of(dir + "/" + name);
  };
  const std::string xyz = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  // SIZE that does not match TYPE, a COUNT or SIZE so large a point's bytes overflow, counts out of range.
  EXPECT_NE(pcd("f2.pcd", "FIELDS x y z\nSIZE 2 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n", "1 2 3\n").find("TYPE F and SIZE 2"),
            std::string::npos);
  EXPECT_NE(pcd("i3.pcd", "FIELDS x y z i\nSIZE 4 4 4 3\nTYPE F F F I\nPOINTS 1\nDATA ascii\n", "1 2 3 4\n").find("SIZE"),
            std::string::npos);
  EXPECT_NE(pcd("count.pcd", xyz + "COUNT 1 1 2147483647\nPOINTS 1\nDATA binary\n", "").find("COUNT"), std::string::npos);
  EXPECT_NE(pcd("wide.pcd", xyz + "COUNT 1 1 1000\nPOINTS 1\nDATA binary\n", "").find("more than 1024 bytes"),
            std::string::npos);
  EXPECT_NE(pcd("points.pcd", xyz + "POINTS 99999999999999999999\nDATA binary\n", "").find("POINTS"), std::string::npos);
  EXPECT_NE(pcd("neg.pcd", xyz + "WIDTH -3\nDATA binary\n", "").find("WIDTH"), std::string::npos);
  EXPECT_NE(pcd("huge.pcd", xyz + "WIDTH 2000000000\nHEIGHT 2\nDATA binary\n", "").find("exceeds"),
            std::string::npos);
  // More data than POINTS says: refused, not silently dropped.
  const std::string two_points(24, '\0');
  EXPECT_NE(pcd("extra.pcd", xyz + "POINTS 1\nDATA binary\n", two_points).find("more than its 1 points"),
            std::string::npos);
  EXPECT_NE(pcd("extra_a.pcd", xyz + "POINTS 1\nDATA ascii\n", "1 2 3\n4 5 6\n").find("more data"), std::string::npos);
  // The exact amount reads.
  EXPECT_EQ(pcd("ok.pcd", xyz + "POINTS 2\nDATA binary\n", std::string(24, '\0')), "<no error>");
}

TEST(PointCloudWorld, NearestPointDistanceEqualsBruteForce) {
  const PointCloudWorld w(random_cloud(3, 3000), 0.1, /*ground=*/true);
  Rng rng(4);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(rng.uniform(-7, 7), rng.uniform(-7, 7), rng.uniform(0, 5));
    EXPECT_NEAR(w.distance(p), w.distance_brute_force(p), 1e-6);
  }
}

TEST(PointCloudWorld, DepthFromSurfacePointsMatchesTheExactMap) {
  PillarsConfig pc;
  pc.x_min = -10, pc.x_max = 10, pc.y_min = -10, pc.y_max = 10;
  pc.start_x = -8, pc.goal_x = 8, pc.start_goal_y_range = 3;
  const GeometricWorld exact(generate_pillars(pc, 9));
  const PointCloudWorld cloud(sample_surface_points(exact, 0.05), 0.1, true);
  const DepthCamera cam;
  Pose pose;
  pose.position = exact.spec().start;
  const DepthImage a = cam.render(exact, pose), b = cam.render(cloud, pose);
  int hits = 0, both = 0;
  std::vector<double> err;
  for (size_t k = 0; k < a.depth.size(); ++k) {
    hits += DepthImage::is_hit(a.depth[k]);
    if (DepthImage::is_hit(a.depth[k]) && DepthImage::is_hit(b.depth[k])) {
      ++both;
      err.push_back(std::abs(a.depth[k] - b.depth[k]));
    }
  }
  std::sort(err.begin(), err.end());
  ASSERT_FALSE(err.empty());
  EXPECT_GT(both, static_cast<int>(hits * 0.97));
  std::printf("point-cloud depth error: median %.3f m, 90%% %.3f m, 99%% %.3f m\n", err[err.size() / 2],
              err[err.size() * 9 / 10], err[err.size() * 99 / 100]);
  EXPECT_LT(err[err.size() / 2], 0.1);
  EXPECT_LT(err[err.size() * 9 / 10], 0.2);  // larger errors only where voxels widen silhouettes
  EXPECT_THROW(PointCloudWorld(PointCloud{}, 0.1, true), Error);
  EXPECT_THROW(PointCloudWorld(random_cloud(1, 10), 0.0, true), Error);
}

}  // namespace
}  // namespace saga::world

namespace saga::world {
namespace {

// The voxel grid's size was once computed in int: one stray far point or a tiny
// voxel wrote out of bounds (AddressSanitizer). Now the size is computed in double and bounded.
TEST(PointCloudWorld, AFarPointOrATinyVoxelIsRefusedNotOverflowed) {
  PointCloud far{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1e30f, 1e30f, 1e30f)};
  EXPECT_NE(saga::testing::error_message([&] { PointCloudWorld(far, 0.1); }).find("use a coarser voxel size"),
            std::string::npos);
  PointCloud near{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(10, 10, 2)};
  EXPECT_NE(saga::testing::error_message([&] { PointCloudWorld(near, 1e-6); }).find("use a coarser voxel size"),
            std::string::npos);
  EXPECT_NO_THROW(PointCloudWorld(near, 0.1));
}

// Found by fuzz_ply: a binary element of no properties and a count of 4e17 looped
// over nothing for hours; list lengths read with the wrong byte order reached 2^60.
TEST(PointCloudIo, PlyCountsBeyondTheFileAreRefused) {
  const std::string dir = saga::testing::temp_dir("ply_counts");
  const auto message = [&](const std::string& bytes) {
    std::ofstream(dir + "/x.ply", std::ios::binary) << bytes;
    return saga::testing::error_message([&] { read_ply(dir + "/x.ply"); });
  };
  const std::string vertex = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
  EXPECT_NE(message("ply\nformat binary_little_endian 1.0\nelement empty 400000000000000000\n" + vertex +
                    "end_header\n" + std::string(12, '\0'))
                .find("claims 400000000000000000 items, more than the file holds"),
            std::string::npos);
  std::string list_first = "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uint int idx\n" + vertex +
                           "end_header\n";
  list_first += std::string("\x7f\xff\xff\xff", 4) + std::string(12, '\0');
  EXPECT_NE(message(list_first).find("overruns the file"), std::string::npos) << message(list_first);
}

}  // namespace
}  // namespace saga::world
