#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/core/text.hpp"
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

namespace {

// The well-formed UTF-8 byte sequences as the Unicode Standard's table 3-7 lists them (first byte
// range, then the second byte's range; later bytes 80..BF), the truth for is_printable_utf8.
bool well_formed_by_table(const std::string& s) {
  struct Row { int lo, hi, n, lo2, hi2; };
  static const Row rows[] = {{0x00, 0x7F, 1, 0, 0},       {0xC2, 0xDF, 2, 0x80, 0xBF}, {0xE0, 0xE0, 3, 0xA0, 0xBF},
                             {0xE1, 0xEC, 3, 0x80, 0xBF}, {0xED, 0xED, 3, 0x80, 0x9F}, {0xEE, 0xEF, 3, 0x80, 0xBF},
                             {0xF0, 0xF0, 4, 0x90, 0xBF}, {0xF1, 0xF3, 4, 0x80, 0xBF}, {0xF4, 0xF4, 4, 0x80, 0x8F}};
  for (size_t i = 0; i < s.size();) {
    const int b = static_cast<unsigned char>(s[i]);
    const Row* row = nullptr;
    for (const Row& r : rows)
      if (b >= r.lo && b <= r.hi) row = &r;
    if (!row || i + static_cast<size_t>(row->n) > s.size()) return false;
    for (int k = 1; k < row->n; ++k) {
      const int t = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
      if (t < (k == 1 ? row->lo2 : 0x80) || t > (k == 1 ? row->hi2 : 0xBF)) return false;
    }
    // Control characters: C0, DEL and C1 (U+0080..U+009F is C2 80..C2 9F).
    if (b < 0x20 || b == 0x7F) return false;
    if (b == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) return false;
    i += static_cast<size_t>(row->n);
  }
  return true;
}

}  // namespace

TEST(Text, PrintableUtf8AgreesWithTheUnicodeTableOverSeededByteStrings) {
  EXPECT_TRUE(saga::is_printable_utf8("saga+check"));
  EXPECT_TRUE(saga::is_printable_utf8("onnx:/home/j\xc3\xb6rg/\xe6\xa8\xa1\xe5\x9e\x8b.onnx \xf0\x9f\x9a\x81"));
  EXPECT_FALSE(saga::is_printable_utf8("a\xff" "b"));        // never in UTF-8
  EXPECT_FALSE(saga::is_printable_utf8("\xc0\xaf"));         // overlong '/'
  EXPECT_FALSE(saga::is_printable_utf8("\xed\xa0\x80"));     // a UTF-16 surrogate
  EXPECT_FALSE(saga::is_printable_utf8("\xf4\x90\x80\x80")); // beyond U+10FFFF
  EXPECT_FALSE(saga::is_printable_utf8("\xe6\xa8"));         // cut short
  EXPECT_FALSE(saga::is_printable_utf8("tab\there"));
  EXPECT_FALSE(saga::is_printable_utf8("\xc2\x85"));         // NEL, a C1 control
  std::mt19937 rng(20261222);
  int valid = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    std::string s;
    const int n = static_cast<int>(rng() % 7);
    for (int k = 0; k < n; ++k) {
      // Mostly bytes that start or continue a sequence, so that many strings are well formed.
      const unsigned r = rng() % 8;
      s.push_back(static_cast<char>(r < 3 ? 0x20 + rng() % 0x60 : r < 6 ? 0x80 + rng() % 0x40 : 0xC0 + rng() % 0x40));
    }
    const bool truth = well_formed_by_table(s);
    valid += truth;
    ASSERT_EQ(saga::is_printable_utf8(s), truth) << "bytes of trial " << trial << " (" << s.size() << ")";
  }
  EXPECT_GT(valid, 20000);  // both answers were tried often
}
