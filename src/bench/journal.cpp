#include "journal.hpp"

#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"

namespace saga::bench::detail {

Journal::Journal(const std::string& path, const std::string& identity) : path_(path) {
  const nlohmann::json header = {{"saga_eval_journal", 1}, {"identity", identity}};
  // A path in the identity whose bytes are not UTF-8 is kept with U+FFFD, and compared so.
  std::string kept = header.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const std::string kept_identity = nlohmann::json::parse(kept).at("identity").get<std::string>();
  if (std::filesystem::exists(path)) {
    std::istringstream in(read_file(path, "evaluation journal"));
    std::string line;
    std::getline(in, line);
    const nlohmann::json found = nlohmann::json::parse(line, nullptr, false);
    if (found.is_discarded() || !found.is_object() || found.value("identity", "") != kept_identity)
      throw error("'", path, "' is the journal of another evaluation (other planners, speeds, episodes, seed, ",
                  "shard or configuration): remove it, or give the same command, or choose another --out");
    std::vector<std::string> lines;
    for (; std::getline(in, line);) lines.push_back(line);
    for (size_t i = 0; i < lines.size(); ++i) {
      try {
        records_.push_back(from_json_line(lines[i]));
        kept += lines[i] + "\n";
      } catch (const Error& e) {
        // Only the last line can be torn (the run was killed while writing it).
        if (i + 1 != lines.size()) throw error("'", path, "' line ", i + 2, ": ", e.what());
      }
    }
  }
  write_file_atomically(path, kept);  // the torn line dropped before anything is appended
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_) throw error("cannot append to the evaluation journal '", path, "'");
}

void Journal::append(const EpisodeRecord& r) {
  const std::string line = to_json_line(r) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    throw error("cannot append to the evaluation journal '", path_, "' (disk full?)");
}

}  // namespace saga::bench::detail
