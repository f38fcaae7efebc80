// twin_dump MODEL OUT_DIR: the inputs and the C++ outputs of a model file, as .npy files, for the
// PyTorch twin to recompute (tests/model/twin_agreement.sh, perf/pytorch/check_agreement.py).
//   depth.npy [8, 1, H, W]: four seeded uniform images and four rendered from seeded pillar maps
//   obs.npy [8, 9]: seeded in [-1, 1]
//   u.npy, score.npy: the trainable form (PlannerNet in eval mode)
//   u_inference.npy, score_inference.npy: the inference form (saga/model/inference.hpp)
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "saga/model/convert.hpp"
#include "support/npy.hpp"
#include "saga/model/inference.hpp"
#include "saga/model/model_file.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

using saga::testing::write_npy;

int main(int argc, char** argv) {
  using namespace saga;
  if (argc != 3) {
    std::fprintf(stderr, "usage: twin_dump MODEL OUT_DIR\n");
    return 2;
  }
  try {
    model::LoadedModel m = model::load_model(argv[1]);
    m.net->eval();
    const model::ModelConfig& mc = m.net->config();
    const std::string out = argv[2];
    torch::manual_seed(21);
    auto depth = torch::empty({8, 1, mc.input_height, mc.input_width});
    depth.narrow(0, 0, 4).copy_(torch::rand({4, 1, mc.input_height, mc.input_width}));
    const world::DepthCamera camera;
    for (int i = 0; i < 4; ++i) {
      const world::GeometricWorld w(world::generate_pillars({}, 100 + static_cast<std::uint64_t>(i)));
      Pose p;
      p.position = w.spec().start + Vec3(2.0 * i, 0.0, 0.0);
      const world::DepthImage d = camera.render(w, p);
      model::depth_into_tensor(d.depth.data(), d.width, d.height, mc.max_depth_m, depth[4 + i].data_ptr<float>());
    }
    const auto obs = torch::rand({8, 9}) * 2 - 1;
    model::NetOutput trainable;
    {
      torch::NoGradGuard no_grad;
      trainable = m.net->forward(depth, obs);
    }
    model::InferenceNet fast(*m.net);
    const model::NetOutput inference = fast.forward(depth, obs);
    write_npy(out + "/depth.npy", depth);
    write_npy(out + "/obs.npy", obs);
    write_npy(out + "/u.npy", trainable.u);
    write_npy(out + "/score.npy", trainable.score);
    write_npy(out + "/u_inference.npy", inference.u);
    write_npy(out + "/score_inference.npy", inference.score);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twin_dump: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
