#pragma once
// Shared pieces of the saga subcommands: configuration options, parsing of vector arguments,
// and messages.
#include <CLI/CLI.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/types.hpp"
#include "saga/world/map.hpp"

namespace saga::cli {

// Thrown when a command stopped by its budget with its work resumable (saga train --max-minutes):
// main() exits with kExitStoppedEarly (75, EX_TEMPFAIL: try again) after the message it printed.
struct StoppedEarly {};
inline constexpr int kExitStoppedEarly = 75;

struct ConfigOptions {
  std::vector<std::string> files;      // --config, merged in order
  std::vector<std::string> overrides;  // --set section.key=value
};

// A command-line parse error (CLI11's) as one line for "saga: error: ...": the option and what
// was wrong, an unknown subcommand with saga's subcommands and the nearest, and where --help is.
std::string parse_error_message(const CLI::App& app, const CLI::ParseError& error, int argc, char** argv);

void add_config_options(CLI::App& app, ConfigOptions& options);
// --seed's check: a whole number >= 0 (CLI11 reads "-1" into an unsigned seed as 2^64 - 1).
const CLI::Validator& seed_check();
// The files merged in order, the overrides, then every section checked (check_every_section).
Config load_config(const ConfigOptions& options);
// Reads every section of the configuration with the reader of the module that owns it, so that
// a key no reader knows, a value of the wrong type or out of range is refused at load, in every
// subcommand, not only in the one that reads that section.
void check_every_section(const Config& config);

// "1,2,3" -> {1, 2, 3}; throws saga::Error naming `what` with the expected count.
std::vector<double> parse_numbers(const std::string& text, const char* what, size_t min_count, size_t max_count);
Pose parse_pose_deg(const std::string& text);

// The pose at a map's start, facing its goal (level).
Pose start_pose(const world::MapSpec& spec);

// Rate limit for progress lines: true at most every 0.25 s on a terminal and every 10 s when
// stderr is a file or pipe (logs stay readable); `last` is the caller's clock.
bool progress_due(std::chrono::steady_clock::time_point& last, bool final_update);

// Creates the folder of a file about to be written, when it has one.
void ensure_parent(const std::string& path);

// The arguments joined by spaces, as run: what manifests and result folders record.
std::string joined_command_line(int argc, char** argv);

}  // namespace saga::cli
