#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <chrono>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <limits>

#include "saga/core/error.hpp"
#include "support/error_message.hpp"
#include "saga/core/frames.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/dataset.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/image_io.hpp"
#include "saga/world/map_io.hpp"

namespace saga::train {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const char* name) { return saga::testing::temp_dir(name, /*create=*/false); }

DatasetConfig small() {
  DatasetConfig c;
  c.maps = 3;
  c.samples_per_map = 30;
  c.map_size_x_m = 20;
  c.map_size_y_m = 20;
  c.pose_margin_m = 4;  // the central 12 x 12 m
  c.seed = 5;
  return c;
}

std::string read(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Dataset, DeterministicCompleteAndCorrect) {
  const std::string a = temp_dir("a"), b = temp_dir("b");
  DatasetConfig ca = small(), cb = small();
  ca.threads = 1;
  cb.threads = 2;
  const auto sa = generate_dataset(ca, {}, a);
  generate_dataset(cb, {}, b);
  EXPECT_EQ(sa.samples, 90);
  for (int m = 0; m < 3; ++m) {
    const std::string f = "/samples/map_000" + std::to_string(m) + ".bin";
    EXPECT_EQ(read(a + f), read(b + f)) << "same seed, same bytes, whatever the thread count";
  }
  const Dataset ds = Dataset::open(a);
  ASSERT_EQ(ds.size(), 90);
  EXPECT_EQ(ds.width(), 160);
  EXPECT_EQ(ds.map_count(), 3);
  // Every sample: clearance, attitude noise, and the depth equals a fresh render (to the mm).
  const world::DepthCamera cam;
  for (std::int64_t i = 0; i < ds.size(); i += 7) {
    const Sample s = ds.sample(i);
    const world::GeometricWorld w(world::load_map(a + "/maps/map_000" + std::to_string(s.map) + ".yaml"));
    EXPECT_GE(w.distance(s.pose.position), 0.5);
    EXPECT_GE(s.pose.position.z(), 0.5);
    EXPECT_LE(s.pose.position.z(), 4.0);
    EXPECT_LE(std::abs(s.pose.position.x()), 6.0);  // inside the central region
    EXPECT_LE(std::abs(s.pose.position.y()), 6.0);
    const world::DepthImage img = cam.render(w, s.pose);
    for (size_t k = 0; k < img.depth.size(); k += 13) {
      if (world::DepthImage::is_hit(img.depth[k])) {
        EXPECT_NEAR(s.depth[k], img.depth[k], 0.0006);
      } else {
        EXPECT_FALSE(world::DepthImage::is_hit(s.depth[k]));
      }
    }
    // The stored ESDF is that map's, and reaches esdf_above_m over the map (no ceiling): above
    // the pillars' tops the distance is to the nearest top, not to a roof.
    const world::EsdfGrid& g = ds.esdfs()[s.map];
    EXPECT_NEAR(g.sample(s.pose.position).distance, w.distance(s.pose.position), 0.15);
    EXPECT_GE(g.origin().z() + g.resolution() * (g.dims().z() - 1), 6.0 + 6.0 - g.resolution() - 1e-9);
    const Vec3 high(s.pose.position.x(), s.pose.position.y(), 11.0);
    EXPECT_NEAR(g.sample(high).distance, w.distance(high), 0.15);
  }
  // A margin that leaves no room is refused by name.
  DatasetConfig bad = small();
  bad.pose_margin_m = 10;
  try {
    generate_dataset(bad, {}, temp_dir("bad"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pose_margin_m"), std::string::npos) << e.what();
  }
}

TEST(Dataset, ResumesAndRefusesAnotherConfig) {
  const std::string a = temp_dir("r");
  const DatasetConfig c = small();
  generate_dataset(c, {}, a);
  const std::string before = read(a + "/samples/map_0001.bin");
  fs::remove(a + "/samples/map_0001.bin");  // as if killed before this map finished
  fs::remove(a + "/manifest.yaml");
  const auto s = generate_dataset(c, {}, a);
  EXPECT_EQ(s.maps_reused, 2);
  EXPECT_EQ(read(a + "/samples/map_0001.bin"), before);
  DatasetConfig other = c;
  other.seed = 6;
  try {
    generate_dataset(other, {}, a);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another configuration"), std::string::npos);
  }
  EXPECT_THROW(Dataset::open(temp_dir("missing")), Error);
  // A truncated sample file is an error naming it.
  const std::string bin = read(a + "/samples/map_0002.bin");
  std::ofstream(a + "/samples/map_0002.bin", std::ios::binary) << bin.substr(0, bin.size() - 100);
  try {
    Dataset::open(a);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("map_0002.bin"), std::string::npos) << e.what();
  }
}

// A manifest of the wrong shape once escaped as a raw YAML exception, a NaN pose was
// taken, and a resume kept a map whose sample file only had an intact header.
TEST(Dataset, CorruptSamplesAndManifestsAreNamedAndResumeVerifiesEverySample) {
  const std::string a = temp_dir("corrupt");
  const DatasetConfig c = small();
  generate_dataset(c, {}, a);
  const std::string bin = read(a + "/samples/map_0000.bin");
  const auto write = [](const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  };
  const auto open_error = [&] { return saga::testing::error_message([&] { Dataset::open(a); }); };
  // The first sample's x is NaN (the pose starts after the 32-byte header).
  std::string nan_pose = bin;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(&nan_pose[32], &nan, sizeof(nan));
  write(a + "/samples/map_0000.bin", nan_pose);
  EXPECT_NE(open_error().find("sample 0 has a non-finite pose"), std::string::npos) << open_error();
  write(a + "/samples/map_0000.bin", bin + "extra");
  EXPECT_NE(open_error().find("5 bytes after its 30 samples"), std::string::npos) << open_error();
  // A resume makes the map again rather than keeping it: every kept sample is verified.
  std::string bad_png = bin;
  bad_png[32 + 52 + 20] ^= 0x55;  // inside the first sample's PNG
  write(a + "/samples/map_0000.bin", bad_png);
  fs::remove(a + "/manifest.yaml");
  EXPECT_EQ(generate_dataset(c, {}, a).maps_reused, 2);
  EXPECT_EQ(read(a + "/samples/map_0000.bin"), bin);
  // Manifests of the wrong shape.
  const std::string manifest = read(a + "/manifest.yaml");
  write(a + "/manifest.yaml", "format: saga-dataset\ncamera: {width: 160, height: 96}\nmaps: [{name: [1, 2]}]\n");
  EXPECT_NE(open_error().find("wrong type or shape"), std::string::npos) << open_error();
  write(a + "/manifest.yaml", "format: saga-dataset\ncamera: {width: 1000000, height: 96}\nmaps: [{name: m}]\n");
  EXPECT_NE(open_error().find("out of range [1, 4096]"), std::string::npos) << open_error();
  write(a + "/manifest.yaml", "format: saga-dataset\ncamera: {width: 160, height: 96}\nmaps: [{name: ../../etc, seed: 1}]\n");
  EXPECT_NE(open_error().find("is not a file name in the dataset"), std::string::npos) << open_error();
  write(a + "/manifest.yaml", "- just\n- a list\n");
  EXPECT_NE(open_error().find("is not a saga dataset manifest"), std::string::npos) << open_error();
  write(a + "/manifest.yaml", manifest);
  EXPECT_EQ(open_error(), "");
}

// Every 16-bit millimetre value survives the store's conversion: metres and back.
TEST(DepthStore, MillimetresRoundTripThroughMetresExactly) {
  for (std::uint32_t mm = 0; mm <= 65535; ++mm)
    ASSERT_EQ(world::depth_to_millimetres(world::depth_from_millimetres(static_cast<std::uint16_t>(mm))), mm) << mm;
}

// The store gives the PNGs' floats, bit for bit; is made once, atomically; and a store that is
// foreign, damaged, truncated or of another sample file is refused by name.
TEST(DepthStore, GivesThePngsDepthAndRefusesADamagedOrForeignStoreByName) {
  const std::string a = temp_dir("store");
  const DatasetConfig c = small();
  generate_dataset(c, {}, a);
  const Dataset png = Dataset::open(a);
  EXPECT_EQ(png.depth_source(), DepthSource::kPng);
  EXPECT_FALSE(fs::exists(a + "/depth")) << "the PNG source writes no store";
  const Dataset store = Dataset::open(a, {}, DepthSource::kStore);
  EXPECT_EQ(store.depth_source(), DepthSource::kStore);
  ASSERT_EQ(store.size(), png.size());
  int inf = 0;
  for (std::int64_t i = 0; i < png.size(); ++i) {
    const Sample p = png.sample(i), s = store.sample(i);
    ASSERT_EQ(p.map, s.map);
    ASSERT_EQ(p.pose.position, s.pose.position);
    ASSERT_EQ(p.depth.size(), s.depth.size());
    ASSERT_EQ(std::memcmp(p.depth.data(), s.depth.data(), p.depth.size() * sizeof(float)), 0) << "sample " << i;
    for (float d : s.depth) inf += std::isinf(d);
  }
  EXPECT_GT(inf, 0) << "the maps' sky: no-return pixels are in the test";
  const std::string path = a + "/depth/map_0001.u16";
  const std::string bytes = read(path);
  EXPECT_EQ(bytes.size(), 48u + 30u * 160u * 96u * 2u);
  for (const auto& e : fs::directory_iterator(a + "/depth"))
    EXPECT_EQ(e.path().extension(), ".u16") << "no temporary file left: " << e.path();
  // Opened again, the store is read, not made again (its bytes and time unchanged).
  const auto made = fs::last_write_time(path);
  Dataset::open(a, {1}, DepthSource::kStore);
  EXPECT_EQ(fs::last_write_time(path), made);
  // Each write a new modification time, seconds apart (a version the once-per-process checks tell
  // apart even where the file system's clock has not ticked since the last one).
  int version = 0;
  const auto write = [&](const std::string& p, const std::string& b) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << b;
    fs::last_write_time(p, fs::file_time_type::clock::now() + std::chrono::seconds(2 * ++version));
  };
  const auto open_error = [&] { return saga::testing::error_message([&] { Dataset::open(a, {}, DepthSource::kStore); }); };
  const auto expect = [&](const std::string& what) {
    const std::string m = open_error();
    EXPECT_NE(m.find(what), std::string::npos) << m;
    EXPECT_NE(m.find("map_0001.u16"), std::string::npos) << m;
    EXPECT_NE(m.find("delete it"), std::string::npos) << m;
  };
  std::string damaged = bytes;
  damaged[48 + 1000] ^= 0x01;
  write(path, damaged);
  expect("is damaged");
  write(path, bytes.substr(0, bytes.size() - 2));
  expect("truncated");
  write(path, "PNG? no, just text of some length, longer than a header would be ...");
  expect("is not a saga depth store");
  write(path, "short");
  expect("is not a saga depth store");
  std::string other = bytes;
  other[32] ^= 0x01;  // the sample file's CRC in the header
  write(path, other);
  expect("was made from another sample file");
  std::string count = bytes;
  count[12] ^= 0x01;
  write(path, count);
  expect("holds 31 images");
  // Deleted, it is made again, the same bytes.
  fs::remove(path);
  EXPECT_EQ(open_error(), "");
  EXPECT_EQ(read(path), bytes);
  // The checksums are computed once per process for each version of the files: a sample file
  // edited in place after its store was checked (same size, a new time) is checked again.
  const std::string samples = a + "/samples/map_0001.bin";
  const std::string sample_bytes = read(samples);
  std::string edited = sample_bytes;
  edited[edited.size() - 10] ^= 0x01;  // inside the last PNG: the records parse as before
  write(samples, edited);
  expect("was made from another sample file");
  write(samples, sample_bytes);  // put back (a new time again): checked again, and accepted
  EXPECT_EQ(open_error(), "");
}

TEST(Augment, DistributionsFollowTheReference) {
  Rng rng(1);
  const MotionLimits lim;
  const AugmentConfig c;
  double vy2 = 0, gx = 0;
  int n = 20000, pulled = 0;
  for (int i = 0; i < n; ++i) {
    const MotionSample m = draw_motion(rng, Pose{}, lim, c);
    EXPECT_GT(m.velocity_body.x(), 0.0);
    EXPECT_LT(m.velocity_body.norm(), 1.2 * lim.max_speed_mps);
    EXPECT_LT(m.accel_body.norm(), 1.2 * lim.max_accel_mps2);
    vy2 += m.velocity_body.y() * m.velocity_body.y();
    gx += m.goal_body.x();
    pulled += m.goal_body.norm() < 9.999;
  }
  // The |v| limit truncates the draw: lateral spread is below the untruncated 0.45 v_max...
  EXPECT_LT(std::sqrt(vy2 / n), 0.45 * 6.0);
  // ...and equals it when the limit is lifted.
  AugmentConfig loose = c;
  loose.limit = 1e9;
  double vy2_loose = 0;
  for (int i = 0; i < n; ++i) {
    const double vy = draw_motion(rng, Pose{}, lim, loose).velocity_body.y();
    vy2_loose += vy * vy;
  }
  EXPECT_NEAR(std::sqrt(vy2_loose / n), 0.45 * 6.0, 0.06);
  EXPECT_NEAR(pulled / static_cast<double>(n), 0.1, 0.01);
  EXPECT_GT(gx / n, 8.0);
  // The pulled goals' lengths are U(0, 10) m, as YOPO's: mean 5, a tenth of them under 1 m.
  Rng rg(9);
  AugmentConfig always = c;
  always.goal_pull_probability = 1.0;
  double len_sum = 0;
  int short_goals = 0;
  for (int i = 0; i < n; ++i) {
    const double len = draw_motion(rg, Pose{}, lim, always).goal_body.norm();
    EXPECT_GE(len, 1e-3);
    EXPECT_LE(len, 10.0);
    len_sum += len;
    short_goals += len < 1.0;
  }
  EXPECT_NEAR(len_sum / n, 5.0, 0.1);
  EXPECT_NEAR(short_goals / static_cast<double>(n), 0.1, 0.01);
  EXPECT_THROW(read_augment_config(Config::from_string("augment: {goal_pull_min_m: 11}", "t")), Error);
  // With attitude, the level-frame draw is rotated into the body frame.
  Pose tilted;
  tilted.pitch_rad = 0.3;
  Rng r1(2), r2(2);
  const MotionSample level = draw_motion(r1, Pose{}, lim, c), body = draw_motion(r2, tilted, lim, c);
  EXPECT_LT((world_from_body(tilted) * body.goal_body - level.goal_body).norm(), 1e-12);
}

}  // namespace
}  // namespace saga::train
