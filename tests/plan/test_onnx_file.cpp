// The ONNX reader of saga's metadata against files built field by field in protobuf's wire
// format, with the other ModelProto fields around them, and every kind of damage refused by name.
#include <cstdint>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "saga/plan/onnx/onnx_file.hpp"
#include "saga/plan/onnx/onnx_planner.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"

namespace saga::plan {
namespace {

using saga::testing::error_message;

std::string varint(std::uint64_t v) {
  std::string s;
  do {
    unsigned char b = v & 0x7f;
    v >>= 7;
    if (v) b |= 0x80;
    s += static_cast<char>(b);
  } while (v);
  return s;
}
std::string key(int field, int type) { return varint(static_cast<std::uint64_t>(field) << 3 | type); }
std::string bytes_field(int field, const std::string& payload) { return key(field, 2) + varint(payload.size()) + payload; }
std::string entry(const std::string& k, const std::string& v) { return bytes_field(14, bytes_field(1, k) + bytes_field(2, v)); }

// ir_version (1, varint), producer_name (2), opset_import (8), a graph (7) of a node, and
// metadata around them; a fixed64 (1) and fixed32 (5) field of a future version skipped.
std::string model(const std::string& metadata) {
  const std::string graph = bytes_field(7, bytes_field(1, bytes_field(1, "x") + bytes_field(2, "y")));
  return key(1, 0) + varint(8) + bytes_field(2, "pytorch") + metadata + graph + bytes_field(8, key(2, 0) + varint(13)) +
         key(99, 1) + std::string(8, '\x01') + key(98, 5) + std::string(4, '\x02');
}

TEST(OnnxFile, MetadataIsReadAroundEveryOtherField) {
  const std::string long_value(300, 'y');  // a two-byte length
  const auto m = onnx_metadata(model(entry("saga_format", "saga-onnx") + entry("saga_config", long_value)), "m.onnx");
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.at("saga_format"), "saga-onnx");
  EXPECT_EQ(m.at("saga_config"), long_value);
  EXPECT_TRUE(onnx_metadata(model(""), "m.onnx").empty());
}

TEST(OnnxFile, DamageIsRefusedByName) {
  const std::string good = model(entry("saga_format", "saga-onnx"));
  // Every truncation of a valid file is refused (or, cut after the graph, still reads).
  for (std::size_t n = 0; n < good.size(); ++n) {
    const std::string cut = good.substr(0, n);
    try {
      onnx_metadata(cut, "cut.onnx");
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("'cut.onnx' is not an ONNX model"), std::string::npos) << e.what();
    }
  }
  EXPECT_NE(error_message([] { onnx_metadata("", "e.onnx"); }).find("an empty file"), std::string::npos);
  EXPECT_NE(error_message([] { onnx_metadata(key(3, 3) + "x", "g.onnx"); }).find("wire type 3"), std::string::npos);
  EXPECT_NE(error_message([] { onnx_metadata(key(2, 2) + varint(1000) + "abc", "l.onnx"); }).find("runs past the end"),
            std::string::npos);
  EXPECT_NE(error_message([] { onnx_metadata(std::string(11, '\xff'), "v.onnx"); }).find("varint"), std::string::npos);
  EXPECT_NE(error_message([] { onnx_metadata(key(0, 0) + varint(1), "z.onnx"); }).find("numbered 0"), std::string::npos);
  EXPECT_NE(error_message([] { onnx_metadata(bytes_field(2, "pytorch"), "n.onnx"); }).find("no graph"), std::string::npos);
  EXPECT_NE(error_message([] { onnx_metadata(model(entry("a", "1") + entry("a", "2")), "d.onnx"); }).find("'a' appears twice"),
            std::string::npos);
  EXPECT_NE(error_message([] { onnx_metadata(model(key(14, 0) + varint(3)), "t.onnx"); }).find("metadata_props of wire type 0"),
            std::string::npos);
}

TEST(OnnxPlanner, FilesThatAreNoSagaExportAreRefusedByName) {
  const std::string dir = saga::testing::temp_dir("onnx_files");
  EXPECT_NE(error_message([&] { OnnxPlanner::from_file(dir + "/none.onnx"); }).find("saga export --model"),
            std::string::npos);
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
    return dir + "/" + name;
  };
  EXPECT_NE(error_message([&] { OnnxPlanner::from_file(write("plain.onnx", model(""))); }).find("has no saga metadata"),
            std::string::npos);
  EXPECT_NE(error_message([&] { OnnxPlanner::from_file(write("text.onnx", "hello, world")); }).find("is not an ONNX model"),
            std::string::npos);
  // saga's metadata over a graph OpenCV cannot import: OpenCV's complaint, with the file's name.
  const std::string bad = write("bad.onnx", model(entry("saga_format", "saga-onnx") + entry("saga_config", "model: {}\n")));
  const std::string message = error_message([&] { OnnxPlanner::from_file(bad); });
  EXPECT_NE(message.find("bad.onnx"), std::string::npos) << message;
}

}  // namespace
}  // namespace saga::plan
