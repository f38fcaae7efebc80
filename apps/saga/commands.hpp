#pragma once
#include <CLI/CLI.hpp>

namespace saga::cli {

// Each registers one subcommand and its callback on `app`.
void register_map(CLI::App& app);
void register_render(CLI::App& app);
void register_demo(CLI::App& app);
#ifdef SAGA_WITH_TORCH
void register_dataset(CLI::App& app);
void register_train(CLI::App& app, int argc, char** argv);
void register_plan(CLI::App& app);
void register_score(CLI::App& app);
void register_fly_demo(CLI::App& app);
void register_eval(CLI::App& app, int argc, char** argv);
#endif

}  // namespace saga::cli
