#pragma once
// The benchmark's tables from its records.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "saga/bench/episode_record.hpp"

namespace saga::bench {

// The paper's table: metrics by speed, planners as columns, success rate over all episodes and
// the other metrics averaged over successful ones; the best value of each row in bold.
std::string results_table_markdown(const std::vector<EpisodeRecord>& records);
std::string results_csv(const std::vector<EpisodeRecord>& records);
// The planners of `records` in the tables' order: the paper's selection first, in the paper's
// columns (SAGA, SAGA w/o PPE, YOPO, Ego-planner, Fast-planner), then the +oracle and then the
// +check variants in the same order; other planners after those of their group, as they first
// appear.
std::vector<std::string> planner_order(const std::vector<EpisodeRecord>& records);

// One planner at one speed, as the table counts and averages it: success over all episodes,
// time, length, safety and smoothness over the successful ones (NaN where none succeeded),
// latency over all.
struct Aggregate {
  int episodes = 0, successes = 0, collisions = 0, timeouts = 0, stalls = 0;
  double time = 0, length = 0, avg_safety = 0, min_safety = 0, smoothness = 0, latency = 0;
};
std::map<std::pair<double, std::string>, Aggregate> aggregate(const std::vector<EpisodeRecord>& records);

// The Wilson score interval of a success rate, k of n at 95% (z = 1.96): {lower, upper}, within
// [0, 1], exact at the ends (0 of n has lower 0); n = 0 gives {0, 1}.
std::pair<double, double> wilson_interval(int successes, int episodes, double z = 1.959963984540054);

}  // namespace saga::bench
