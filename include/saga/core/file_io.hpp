#pragma once
// Whole-file reads and atomic writes, the one implementation every module uses.
#include <string>

namespace saga {

// The bytes of the regular file at `path`. Throws saga::Error naming `what` (e.g. "config file")
// and the path when it is missing, a folder or unreadable.
std::string read_file(const std::string& path, const std::string& what = "file");

// Writes `contents` to `path` through a temporary file in the same folder and a rename, so a
// reader never sees a partial file. Throws saga::Error naming the path when it is empty, when its
// folder does not exist, when something other than a regular file is there (a folder, a device,
// a FIFO, a symbolic link: never replaced), or when the write fails.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace saga
