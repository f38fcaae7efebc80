#pragma once
// The flights of closed-loop training (saga/train/closed_loop.hpp): the network being trained,
// alone (no depth check), with the arrival stop every flight ends with, flown in the benchmark's
// closed loop (SO3 vehicle, camera and control rates) on the round's maps at each speed. A library
// of its own (saga::closed_loop) because it needs the simulator, which saga::train does not.
#include "saga/plan/stack/flight_stack.hpp"
#include "saga/sim/simulator.hpp"
#include "saga/train/closed_loop.hpp"

namespace saga::train {

struct ClosedLoopFlights {
  ClosedLoopConfig loop;            // speeds, states kept, threads
  sim::Simulator simulator;         // each flight at its speed; the states' depth is rendered with its camera too
  plan::FlightStackConfig stack;    // the arrival stop (and the limits the speeds scale from)
  double goal_length_m = 10.0;      // augment.goal_length_m: a farther goal is kept at this distance
};

// Sections closed_loop, episode, camera, quadrotor, controller, the flight stack's, and augment's goal length.
ClosedLoopFlights read_closed_loop_flights(const Config& config);

// The collector saga train uses: every round's flights deterministic for the weights (one thread
// of inference a flight, flights in parallel).
ClosedLoopCollector make_closed_loop_collector(const ClosedLoopFlights& flights);

}  // namespace saga::train
