#pragma once
// Closed-loop states in training (DAgger with the training cost as the teacher): at set epochs
// the network being trained flies the bank's training maps in the benchmark's closed loop, the
// states it planned from are kept with their depth, and a share of every later batch is drawn
// from them. The label of a flown state is its J on the true map, as for every sample, so no
// expert is needed. This header is the training side (the states, their files, the settings);
// saga/train/closed_loop_flights.hpp flies them.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/types.hpp"
#include "saga/model/networks.hpp"
#include "saga/train/augment.hpp"
#include "saga/world/map.hpp"

namespace saga::train {

struct ClosedLoopConfig {
  double share = 0.0;         // of each batch drawn from flown states once there are some (0 = off, the paper's)
  int first_epoch = 1;        // the first round flies before this epoch (0-based: after the first epoch)
  int every_epochs = 1;       // and another every this many epochs
  int maps = 8;               // training maps flown per round (a seeded draw from the bank)
  std::vector<double> speeds{2.0, 3.0, 4.0};  // each map flown at each speed
  int keep_every = 3;         // of a flight's plans, every this-many-th state is kept (30 Hz -> 10 Hz)
  int rounds_kept = 2;        // the batches draw from the last this-many rounds' states
  int threads = 0;            // flights in parallel (0 = all cores)

  bool enabled() const { return share > 0.0; }
  // Whether a round flies before epoch `epoch` (0-based).
  bool round_before(int epoch) const {
    return enabled() && epoch >= first_epoch && (epoch - first_epoch) % every_epochs == 0;
  }
};

// Section `closed_loop`; throws saga::Error naming the key for an unknown key or a bad value.
ClosedLoopConfig read_closed_loop_config(const Config& config);

// One kept state, in the units of the training speed (the network's view: velocity / r,
// acceleration / r^2 at the flight's speed ratio r, the goal no farther than the augmentation's
// goal length), with its depth rendered at the pose.
struct FlownState {
  int map = 0;                       // index into the round's maps
  Pose pose;                         // where it planned from
  MotionSample motion;               // body frame
  std::vector<std::uint16_t> depth_mm;  // width x height, row-major, millimetres (0 = no return), as a dataset stores depth
};

// What one round of flights gives.
struct ClosedLoopRound {
  int epoch = 0;                     // it flew before this epoch
  std::vector<int> maps;             // the bank's training map indices flown
  int width = 0, height = 0;         // of the depth images
  std::vector<FlownState> states;
  struct Flights {
    double speed = 0.0;
    int flights = 0, successes = 0, collisions = 0;
  };
  std::vector<Flights> by_speed;     // the round's own flights, per speed
};

// Flies `net` (in eval mode, not changed) on `maps` (the flights' worlds, start and goal theirs,
// every other one flown the other way) and returns their states; `maps` index the round's maps.
using ClosedLoopCollector =
    std::function<ClosedLoopRound(model::PlannerNet& net, int epoch, const std::vector<world::MapSpec>& maps)>;

// A round's file (RUN/closed-loop/epoch-NNN.states), written atomically; reading checks its
// magic, sizes and every state's finiteness and throws saga::Error naming the file.
void save_round(const ClosedLoopRound& round, const std::string& path);
ClosedLoopRound load_round(const std::string& path);
// Its flights' outcomes as rows of `csv_path` (epoch, speed, flights, successes, collisions,
// states; one row a speed), rewritten atomically, the rows of an earlier try of the same epoch replaced.
void record_round_outcomes(const ClosedLoopRound& round, const std::string& csv_path);

}  // namespace saga::train
