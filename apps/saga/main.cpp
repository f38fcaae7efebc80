// The saga command line: one subcommand per job (the README's command line).
#include <CLI/CLI.hpp>

#include <exception>
#include <filesystem>
#include <iostream>
#include <new>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saga/core/allocator.hpp"
#include "saga/core/error.hpp"

int main(int argc, char** argv) {
  saga::keep_freed_memory();  // large activation buffers stay in the heap between calls
  CLI::App app{"saga: self-attention, goal-aware anchor-based local planner for quadrotors"};
  app.set_version_flag("--version", std::string("saga ") + saga::version());
  app.require_subcommand(1);
  saga::cli::register_demo(app);
  saga::cli::register_map(app);
  saga::cli::register_render(app);
  saga::cli::register_eval(app, argc, argv);
  saga::cli::register_plan(app);
#ifdef SAGA_WITH_TORCH
  saga::cli::register_export(app);
  saga::cli::register_dataset(app);
  saga::cli::register_train(app, argc, argv);
  saga::cli::register_score(app);
  saga::cli::register_select(app, argc, argv);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "saga: error: " << saga::cli::parse_error_message(app, e, argc, argv) << "\n";
    return 2;
  } catch (const saga::cli::StoppedEarly&) {
    return saga::cli::kExitStoppedEarly;
  } catch (const saga::Error& e) {
    std::cerr << "saga: error: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder that cannot be made or read: the paths are in the message.
    std::cerr << "saga: error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "saga: error: out of memory (a size in the input or the configuration is too large for this machine)\n";
    return 2;
  } catch (const std::exception& e) {
    // A failure the code did not anticipate: one line, without LibTorch's backtrace.
    std::string what = e.what();
    if (const auto eol = what.find('\n'); eol != std::string::npos) what.resize(eol);
    std::cerr << "saga: unexpected error: " << what << "\n";
    return 3;
  }
  return 0;
}
