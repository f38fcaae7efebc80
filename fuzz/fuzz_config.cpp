// A configuration file plus one --set: the first line of the input is the assignment, the rest
// the YAML file. Every LibTorch-free section reader then reads the merged tree.
#include "fuzz_support.hpp"
#include "saga/core/config.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/plan/stack/flight_stack.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/esdf.hpp"
#include "saga/world/generators.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return saga::fuzz::expect_only_saga_errors([&] {
    const saga::Config config = saga::fuzz::config_from_input(data, size);
    const auto readers = {
        +[](const saga::Config& c) { saga::read_lattice(c); },
        +[](const saga::Config& c) { saga::read_motion_limits(c); },
        +[](const saga::Config& c) { saga::read_cost_weights(c); },
        +[](const saga::Config& c) { saga::world::read_camera(c); },
        +[](const saga::Config& c) { saga::world::read_esdf(c); },
        +[](const saga::Config& c) { saga::mapping::read_occupancy_config(c); },
        +[](const saga::Config& c) { saga::plan::read_flight_stack_config(c, "models"); },
        +[](const saga::Config& c) { saga::sim::read_episode_config(c); },
        +[](const saga::Config& c) { saga::sim::read_quadrotor_params(c); },
        +[](const saga::Config& c) { saga::sim::read_controller_gains(c); },
        // A map from the generators' sections, the way `saga map` makes one.
        +[](const saga::Config& c) { saga::world::generate_map("pillars+rings", c, 1); },
        +[](const saga::Config& c) { saga::world::generate_map("forest", c, 1); },
        +[](const saga::Config& c) { saga::world::generate_map("walls", c, 1); },
    };
    for (const auto& read : readers) saga::fuzz::expect_only_saga_errors([&] { read(config); });
  });
}
