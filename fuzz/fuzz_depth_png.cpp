// 16-bit PNG depth images (millimetres), decoded from memory.
#include "fuzz_support.hpp"
#include "saga/world/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return saga::fuzz::expect_only_saga_errors([&] {
    (void)saga::world::decode_depth_png_mm(reinterpret_cast<const char*>(data), size, "fuzz.png");
  });
}
