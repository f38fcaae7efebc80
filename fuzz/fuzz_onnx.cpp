// ONNX files for the planner name onnx:FILE (saga export): saga's metadata reader
// (saga/plan/onnx/onnx_file.hpp), then, for a file it accepts, the whole load through OpenCV's
// ONNX importer and one forward pass (OnnxPlanner::from_file): what a damaged file on a vehicle
// meets.
#include "fuzz_support.hpp"
#include "saga/plan/onnx/onnx_file.hpp"
#include "saga/plan/onnx/onnx_planner.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  bool readable = false;
  saga::fuzz::expect_only_saga_errors([&] {
    (void)saga::plan::onnx_metadata(bytes, "fuzz.onnx");
    readable = true;
  });
  if (!readable) return 0;
  const std::string path = saga::fuzz::write_scratch(data, size, ".onnx");
  return saga::fuzz::expect_only_saga_errors([&] { (void)saga::plan::OnnxPlanner::from_file(path); });
}
