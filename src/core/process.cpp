#include "saga/core/process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>

#include "saga/core/error.hpp"

extern char** environ;

namespace saga {

pid_t spawn_process(const std::vector<std::string>& argv, const SpawnOptions& options) {
  if (argv.empty() || argv[0].empty()) throw error("spawn_process: no program to start");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  const std::string out = options.quiet ? std::string("/dev/null") : options.log;
  if (!out.empty()) {
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  }
  if (options.own_group) {
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  }
  pid_t pid = 0;
  const std::string& program = options.program.empty() ? argv[0] : options.program;
  const bool on_path = program.find('/') == std::string::npos;
  const int rc = on_path ? posix_spawnp(&pid, program.c_str(), &actions, &attr, args.data(), environ)
                         : posix_spawn(&pid, program.c_str(), &actions, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw error("cannot start '", program, "': ", std::strerror(rc));
  return pid;
}

int exit_status(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 128;
}

int wait_process(pid_t pid) {
  int status = 0;
  for (;;) {
    if (waitpid(pid, &status, 0) >= 0) return exit_status(status);
    if (errno != EINTR) return -1;
  }
}

int run_process(const std::vector<std::string>& argv, const SpawnOptions& options) {
  pid_t pid = 0;
  try {
    pid = spawn_process(argv, options);
  } catch (const Error&) {
    return -1;
  }
  return wait_process(pid);
}

}  // namespace saga
