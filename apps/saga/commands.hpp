#pragma once
#include <CLI/CLI.hpp>

namespace saga::cli {

// Each registers one subcommand and its callback on `app`.
void register_map(CLI::App& app);
void register_render(CLI::App& app);
void register_demo(CLI::App& app);  // flies SAGA, or Ego-planner in a build without LibTorch
void register_eval(CLI::App& app, int argc, char** argv);
void register_plan(CLI::App& app);  // --model with LibTorch, --onnx in every build
#ifdef SAGA_WITH_TORCH
void register_export(CLI::App& app);
void register_dataset(CLI::App& app);
void register_train(CLI::App& app, int argc, char** argv);
void register_score(CLI::App& app);
void register_select(CLI::App& app, int argc, char** argv);  // the epoch of a run to ship
#endif

}  // namespace saga::cli
