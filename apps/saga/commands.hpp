#pragma once
#include <CLI/CLI.hpp>

namespace saga::cli {

// Each registers one subcommand and its callback on `app`.
void register_map(CLI::App& app);
void register_render(CLI::App& app);
void register_demo(CLI::App& app);

}  // namespace saga::cli
