// Map YAML: parsed, validated, built into a world and queried once.
#include "fuzz_support.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  return saga::fuzz::expect_only_saga_errors([&] {
    saga::world::MapSpec spec = saga::world::map_from_yaml(text, "fuzz.yaml");
    const saga::Vec3 start = spec.start;
    const saga::world::GeometricWorld world(std::move(spec));
    (void)world.distance(start);
    (void)world.raycast(start, saga::Vec3(1, 0, 0), 10.0);
  });
}
