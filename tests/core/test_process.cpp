#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>

#include "saga/core/error.hpp"
#include "saga/core/process.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"

using namespace saga;

namespace {
std::string read(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
}  // namespace

// Exit codes as they come, a signal as 128 + its number, a program that is not there refused by name.
TEST(Process, GivesExitCodesSignalsAndRefusesAMissingProgramByName) {
  EXPECT_EQ(run_process({"sh", "-c", "exit 0"}), 0);
  EXPECT_EQ(run_process({"sh", "-c", "exit 3"}), 3);
  EXPECT_EQ(run_process({"/bin/sh", "-c", "kill -9 $$"}), 128 + 9);
  EXPECT_EQ(run_process({"no-such-program-of-saga"}), -1);
  const std::string m = saga::testing::error_message([] { spawn_process({"no-such-program-of-saga"}); });
  EXPECT_NE(m.find("cannot start 'no-such-program-of-saga'"), std::string::npos) << m;
  EXPECT_NE(saga::testing::error_message([] { spawn_process({}); }), "");
}

// Where its output goes: a log file with both streams, or nowhere; its own process group; a
// program other than argv[0] (argv[0] as given).
TEST(Process, LogsQuietsGroupsAndRunsAnotherProgramThanArgvZero) {
  const std::string dir = saga::testing::temp_dir("process");
  SpawnOptions log;
  log.log = dir + "/out.log";
  EXPECT_EQ(run_process({"sh", "-c", "echo to-out; echo to-err >&2"}, log), 0);
  EXPECT_EQ(read(log.log), "to-out\nto-err\n");
  SpawnOptions quiet;
  quiet.quiet = true;
  EXPECT_EQ(run_process({"sh", "-c", "echo nothing"}, quiet), 0);
  SpawnOptions group;
  group.own_group = true;
  group.log = dir + "/group.log";
  // /proc/PID/stat's fifth field is the process group (the second, "(sh)", has no space).
  const pid_t pid = spawn_process({"sh", "-c", "read -r a b c d pgrp rest < /proc/$$/stat; echo $pgrp"}, group);
  EXPECT_EQ(wait_process(pid), 0);
  EXPECT_EQ(std::stoi(read(group.log)), pid);  // its process group is its own pid
  SpawnOptions other;
  other.program = "/bin/sh";
  other.log = dir + "/argv0.log";
  EXPECT_EQ(run_process({"named-as-typed", "-c", "echo $0"}, other), 0);
  EXPECT_EQ(read(other.log), "named-as-typed\n");
}
