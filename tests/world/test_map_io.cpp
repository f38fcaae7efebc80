#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <filesystem>
#include <fstream>

#include "saga/core/error.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/map_io.hpp"
#include "support/random_maps.hpp"

namespace saga::world {
namespace {

using saga::testing::temp_dir;

std::string error_of(const std::string& path) {
  try {
    load_map(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(MapIo, RoundTripIsExact) {
  const std::string dir = temp_dir();
  for (const MapSpec& m : {testing::mixed_map(1), generate_map("pillars+rings", Config(), 3),
                           generate_map("walls", Config(), 3)}) {
    save_map(m, dir + "/m.yaml");
    const MapSpec back = load_map(dir + "/m.yaml");
    EXPECT_EQ(map_to_yaml(back), map_to_yaml(m));
    ASSERT_EQ(back.obstacles.size(), m.obstacles.size());
    for (size_t i = 0; i < m.obstacles.size(); ++i) {
      EXPECT_EQ(bounds(back.obstacles[i]).min, bounds(m.obstacles[i]).min);
      EXPECT_EQ(bounds(back.obstacles[i]).max, bounds(m.obstacles[i]).max);
    }
    EXPECT_EQ(back.start, m.start);
    EXPECT_EQ(back.seed, m.seed);
  }
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(MapIo, BadFilesNameTheProblem) {
  const std::string dir = temp_dir();
  EXPECT_NE(error_of(dir + "/missing.yaml").find("cannot be opened"), std::string::npos);
  write(dir + "/bad.yaml", "format: [unclosed");
  EXPECT_NE(error_of(dir + "/bad.yaml").find("not valid YAML"), std::string::npos);
  write(dir + "/other.yaml", "name: something else\n");
  EXPECT_NE(error_of(dir + "/other.yaml").find("not a saga map"), std::string::npos);
  const std::string good = map_to_yaml(testing::mixed_map(2));
  std::string v2 = good;
  v2.replace(v2.find("version: 1"), 10, "version: 9");
  write(dir + "/v2.yaml", v2);
  EXPECT_NE(error_of(dir + "/v2.yaml").find("version 9"), std::string::npos);
  std::string unknown = good;
  unknown.replace(unknown.find("type: box"), 9, "type: cone");
  write(dir + "/unknown.yaml", unknown);
  EXPECT_NE(error_of(dir + "/unknown.yaml").find("unknown type 'cone'"), std::string::npos);
  std::string negative = good;
  const auto r = negative.find("radius: ");
  negative.replace(r, 8, "radius: -");
  write(dir + "/neg.yaml", negative);
  EXPECT_NE(error_of(dir + "/neg.yaml").find("radius"), std::string::npos);
  write(dir + "/trunc.yaml", good.substr(0, good.size() / 2));
  EXPECT_NE(error_of(dir + "/trunc.yaml"), "<no error>");
  EXPECT_NE(error_of(dir + "/trunc.yaml").find(dir + "/trunc.yaml"), std::string::npos);
  EXPECT_THROW(load_world(dir + "/map.obj"), Error);
  EXPECT_THROW(save_map(testing::mixed_map(1), "/nonexistent_dir/m.yaml"), Error);
}

}  // namespace
}  // namespace saga::world
