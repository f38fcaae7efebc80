// The saga command line: one subcommand per job (see DESIGN.md).
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "commands.hpp"
#include "saga/core/allocator.hpp"
#include "saga/core/error.hpp"

int main(int argc, char** argv) {
  saga::keep_freed_memory();  // large activation buffers stay in the heap between calls
  CLI::App app{"saga: self-attention, goal-aware anchor-based local planner for quadrotors"};
  app.set_version_flag("--version", std::string("saga ") + saga::version());
  app.require_subcommand(1);
#ifdef SAGA_WITH_TORCH
  saga::cli::register_fly_demo(app);
#else
  saga::cli::register_demo(app);  // without LibTorch: the map and depth pictures
#endif
  saga::cli::register_map(app);
  saga::cli::register_render(app);
#ifdef SAGA_WITH_TORCH
  saga::cli::register_dataset(app);
  saga::cli::register_train(app, argc, argv);
  saga::cli::register_plan(app);
  saga::cli::register_score(app);
  saga::cli::register_eval(app, argc, argv);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const saga::Error& e) {
    std::cerr << "saga: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "saga: unexpected error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
