#pragma once
// Scratch folders for a test process: all under one folder in the system temp directory that is
// removed when the process exits, so test runs leave nothing behind.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace saga::testing {

namespace detail {
struct TempRoot {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("saga_test_" + std::to_string(::getpid()));
  ~TempRoot() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};
inline const std::filesystem::path& temp_root() {
  static TempRoot root;
  return root.path;
}
}  // namespace detail

// The folder `name` inside this process's scratch root: created empty when `create`, otherwise
// a path that does not exist yet (for code that must create it itself).
inline std::string temp_dir(const std::string& name = "scratch", bool create = true) {
  const auto d = detail::temp_root() / name;
  std::filesystem::remove_all(d);
  if (create) std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace saga::testing
