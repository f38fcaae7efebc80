#pragma once
// saga train --nproc N: the ranks of a data-parallel run on this machine, each its own process of
// this executable with --world-size N --rank R --master 127.0.0.1:PORT (a free port) in place of
// --nproc; their output is this terminal's. Ends when every rank has: a rank that fails ends the
// others (each, its collectives timing out, within the run's timeout; then they are stopped).
#include <string>
#include <vector>

namespace saga::cli {

// `argv`: this process's command line; `extra`: arguments every rank gets beside it. Returns 0
// when every rank succeeded, kExitStoppedEarly (75) when every rank stopped at the run's
// checkpoint by its budget (--max-steps); throws saga::Error naming the first rank that did neither.
int launch_ranks(const std::vector<std::string>& argv, int nproc, double timeout_s,
                 const std::vector<std::string>& extra);

}  // namespace saga::cli
