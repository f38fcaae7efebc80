#pragma once
// The reductions of a data-parallel run (saga/train/distributed.hpp) over a run's own types: the
// loss sums, a digest of the weights the ranks compare, the batch-norm statistics. Internal to
// saga::train.
#include <string>

#include "saga/model/networks.hpp"
#include "saga/train/distributed.hpp"
#include "evaluation.hpp"

namespace saga::train::detail {

// Data-parallel runs (saga/train/distributed.hpp): `a`'s sums over every rank, in place; a digest
// of every parameter's and buffer's bytes (ranks compare it); the float buffers (the batch-norm
// running statistics) replaced by their mean over the ranks.
void sum_over_ranks(Averages& a, Collective& col);
std::string weights_digest(const model::PlannerNet& net);
void average_buffers_over_ranks(model::PlannerNet& net, Collective& col);

}  // namespace saga::train::detail
