// PCD (ascii, binary, binary_compressed) into a point-cloud world: the parser, then the voxel map.
#include "fuzz_support.hpp"
#include "saga/world/point_cloud_io.hpp"
#include "saga/world/point_cloud_world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = saga::fuzz::write_scratch(data, size, ".pcd");
  return saga::fuzz::expect_only_saga_errors([&] {
    saga::world::PointCloud cloud = saga::world::read_pcd(path);
    if (!cloud.empty()) saga::world::PointCloudWorld world(std::move(cloud), 0.5);
  });
}
