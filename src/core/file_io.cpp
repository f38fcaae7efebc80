#include "saga/core/file_io.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "saga/core/error.hpp"

namespace saga {

namespace fs = std::filesystem;

std::string read_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (path.empty() || !fs::exists(st)) throw error(what, " '", path, "' cannot be opened (does it exist?)");
  if (fs::is_directory(st)) throw error(what, " '", path, "' is a folder, not a file");
  // A FIFO would block the read forever, a device (/dev/zero) never end: regular files only.
  if (!fs::is_regular_file(st))
    throw error(what, " '", path, "' is ", fs::is_fifo(st) ? "a FIFO" : fs::is_socket(st) ? "a socket" : "a device",
                ", not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw error(what, " '", path, "' cannot be opened (permissions?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw error(what, " '", path, "' could not be read");
  return ss.str();
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  if (path.empty()) throw error("cannot write a file with an empty path");
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path() && !fs::is_directory(target.parent_path(), ec))
    throw error("cannot write '", path, "': folder '", target.parent_path().string(), "' does not exist");
  const fs::file_status st = fs::symlink_status(target, ec);
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw error("cannot write '", path, "': it is ",
                fs::is_directory(st) ? "a folder" : fs::is_symlink(st) ? "a symbolic link" : "not a regular file",
                " (only regular files are replaced)");
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw error("cannot write '", tmp, "' (permissions or disk?)");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw error("writing '", path, "' failed (disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw error("cannot move '", tmp, "' to '", path, "'");
  }
}

}  // namespace saga
