#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"

namespace saga {
namespace {

namespace fs = std::filesystem;

TEST(FileIo, WritesAtomicallyAndReadsBack) {
  const std::string dir = testing::temp_dir("file_io");
  const std::string path = dir + "/a.txt";
  std::string bytes(100000, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7919 % 251);
  write_file_atomically(path, bytes);
  EXPECT_EQ(read_file(path), bytes);
  write_file_atomically(path, "shorter");  // replaces a regular file
  EXPECT_EQ(read_file(path), "shorter");
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "a.txt");  // no temporary left
}

TEST(FileIo, RefusesWhatIsNotARegularFileByName) {
  const std::string dir = testing::temp_dir("file_io_bad");
  const auto message = [](const std::function<void()>& f) { return testing::error_message(f); };
  EXPECT_NE(message([&] { read_file(dir + "/none", "config file"); }).find("config file '" + dir + "/none'"),
            std::string::npos);
  EXPECT_NE(message([&] { read_file(dir, "map file"); }).find("is a folder"), std::string::npos);
  EXPECT_NE(message([] { write_file_atomically("", "x"); }).find("empty path"), std::string::npos);
  EXPECT_NE(message([&] { write_file_atomically(dir + "/no/such/x", "x"); }).find("does not exist"), std::string::npos);
  EXPECT_NE(message([&] { write_file_atomically(dir, "x"); }).find("a folder"), std::string::npos);
  // A symbolic link and a FIFO are left as they are, and so is the file the link points to.
  write_file_atomically(dir + "/target", "kept");
  fs::create_symlink(dir + "/target", dir + "/link");
  EXPECT_NE(message([&] { write_file_atomically(dir + "/link", "x"); }).find("symbolic link"), std::string::npos);
  EXPECT_EQ(read_file(dir + "/target"), "kept");
  ASSERT_EQ(::mkfifo((dir + "/fifo").c_str(), 0600), 0);
  EXPECT_NE(message([&] { write_file_atomically(dir + "/fifo", "x"); }).find("not a regular file"), std::string::npos);
  EXPECT_TRUE(fs::is_fifo(dir + "/fifo"));
}

}  // namespace
}  // namespace saga
