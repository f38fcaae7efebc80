#pragma once
// The benchmark's tables from its records.
#include <string>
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

}  // namespace saga::bench
