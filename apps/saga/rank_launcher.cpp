#include "rank_launcher.hpp"

#include "cli_common.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "saga/core/error.hpp"
#include "saga/core/process.hpp"

namespace saga::cli {

namespace {

int free_loopback_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) throw error("train --nproc: no socket for a free port: ", std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(s);
    throw error("train --nproc: no free port on 127.0.0.1: ", std::strerror(errno));
  }
  ::close(s);
  return ntohs(a.sin_port);
}

// argv without --nproc N / --nproc=N.
std::vector<std::string> without_nproc(const std::vector<std::string>& argv) {
  std::vector<std::string> out;
  for (size_t i = 0; i < argv.size(); ++i) {
    if (argv[i] == "--nproc") {
      ++i;
      continue;
    }
    if (argv[i].rfind("--nproc=", 0) == 0) continue;
    out.push_back(argv[i]);
  }
  return out;
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + strsignal(WTERMSIG(status));
  return "ended";
}

}  // namespace

int launch_ranks(const std::vector<std::string>& argv, int nproc, double timeout_s,
                 const std::vector<std::string>& extra) {
  if (nproc < 1 || nproc > 256) throw error("--nproc must be in 1..256, got ", nproc);
  const std::string master = "127.0.0.1:" + std::to_string(free_loopback_port());
  std::vector<pid_t> pids;
  const auto stop_all = [&pids](int sig) {
    for (pid_t p : pids)
      if (p > 0) ::kill(p, sig);
  };
  for (int r = 0; r < nproc; ++r) {
    std::vector<std::string> args = without_nproc(argv);
    args.insert(args.end(), extra.begin(), extra.end());
    for (const std::string& a : {std::string("--world-size"), std::to_string(nproc), std::string("--rank"),
                                 std::to_string(r), std::string("--master"), master})
      args.push_back(a);
    SpawnOptions self;
    self.program = "/proc/self/exe";  // this program, with the command line as it was typed
    try {
      pids.push_back(spawn_process(args, self));
    } catch (const Error& e) {
      stop_all(SIGTERM);
      throw error("train --nproc: could not start rank ", r, ": ", e.what());
    }
  }
  // Wait for all; after the first failure the others have the run's timeout to end on their own.
  int failed_rank = -1, failed_status = 0, alive = nproc, stopped = 0;
  std::chrono::steady_clock::time_point deadline{};
  while (alive > 0) {
    int status = 0;
    const pid_t p = ::waitpid(-1, &status, failed_rank >= 0 ? WNOHANG : 0);
    if (p > 0) {
      for (int r = 0; r < nproc; ++r)
        if (pids[static_cast<size_t>(r)] == p) {
          pids[static_cast<size_t>(r)] = -1;
          --alive;
          const bool budget = WIFEXITED(status) && WEXITSTATUS(status) == kExitStoppedEarly;
          stopped += budget ? 1 : 0;
          const bool ok = WIFEXITED(status) && (WEXITSTATUS(status) == 0 || budget);
          if (!ok && failed_rank < 0) {
            failed_rank = r;
            failed_status = status;
            deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long long>((timeout_s + 30.0) * 1000.0));
          }
        }
      continue;
    }
    if (p < 0 && errno != EINTR) break;
    if (failed_rank >= 0 && std::chrono::steady_clock::now() > deadline) {
      stop_all(SIGKILL);
      deadline = std::chrono::steady_clock::now() + std::chrono::hours(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (failed_rank >= 0)
    throw error("train --nproc ", nproc, ": rank ", failed_rank, " ", describe(failed_status),
                WIFEXITED(failed_status) ? " (its error is above)" : "", "; the run folder keeps its last checkpoint: the same command with --resume "
                "continues it");
  if (stopped == nproc) return kExitStoppedEarly;
  if (stopped > 0) throw error("train --nproc ", nproc, ": ", stopped, " of the ranks stopped by the budget, the others ended the run");
  return 0;
}

}  // namespace saga::cli
