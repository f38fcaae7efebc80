#pragma once
// Starting and waiting for child processes, one way for the whole project (saga export's
// exporter, saga train --nproc's ranks, the tests' servers): posix_spawn, no shell.
#include <sys/types.h>

#include <string>
#include <vector>

namespace saga {

struct SpawnOptions {
  bool quiet = false;      // its stdout and stderr to /dev/null
  std::string log;         // else, where not empty: both into this file (truncated)
  bool own_group = false;  // in a process group of its own, so that kill(-pid, ...) ends its children too
  std::string program;     // the file to run where it is not argv[0] ("/proc/self/exe": this program)
};

// Starts argv (the program looked up on PATH unless it holds a '/').
// Throws saga::Error naming the program and the reason when it cannot start.
pid_t spawn_process(const std::vector<std::string>& argv, const SpawnOptions& options = {});

// A waitpid status as one number: the exit code, or 128 + the signal that ended it.
int exit_status(int wait_status);

// Waits for `pid`; its exit_status, or -1 when it cannot be waited for.
int wait_process(pid_t pid);

// spawn_process, then wait_process; -1 when it cannot start.
int run_process(const std::vector<std::string>& argv, const SpawnOptions& options = {});

}  // namespace saga
