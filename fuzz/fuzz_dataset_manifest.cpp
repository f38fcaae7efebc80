// A dataset's manifest.yaml: a small dataset is generated once, then every input replaces its
// manifest and the dataset is opened (the manifest names the maps, the samples and their sizes).
// The dataset is made in LLVMFuzzerInitialize, not by the first input: under ASan its generation
// takes longer than the per-input timeout (-timeout=20), which then reported the first input
// (whatever it was) as a timeout.
#include <filesystem>

#include "fuzz_support.hpp"
#include "saga/train/dataset.hpp"
#include "saga/world/camera.hpp"

namespace {

std::string dataset_dir() {
  static const std::string dir = [] {
    const std::string d = saga::fuzz::scratch_path(".dataset");
    saga::train::DatasetConfig c;
    c.maps = 1;
    c.samples_per_map = 2;
    c.map_size_x_m = c.map_size_y_m = 24.0;
    c.pose_margin_m = 4.0;
    std::filesystem::remove_all(d);
    saga::train::generate_dataset(c, saga::world::CameraConfig{}, d);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)dataset_dir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string dir = dataset_dir();
  {
    std::ofstream out(dir + "/manifest.yaml", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  return saga::fuzz::expect_only_saga_errors([&] { (void)saga::train::Dataset::open(dir); });
}
