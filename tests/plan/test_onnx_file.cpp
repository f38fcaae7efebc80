// The ONNX reader of saga's metadata against files built field by field in protobuf's wire
// format, with the other ModelProto fields around them, and every kind of damage refused by name.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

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

// The same around a graph of the given fields.
std::string model_around(const std::string& graph_fields) {
  return key(1, 0) + varint(8) + bytes_field(7, graph_fields) + bytes_field(8, key(2, 0) + varint(13));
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

// TensorProto fields: dims (1), data_type (2), float_data (4), int32_data (5), int64_data (7),
// name (8), raw_data (9), double_data (10), data_location (14).
std::string packed_varints(int field, const std::vector<std::uint64_t>& values) {
  std::string payload;
  for (const auto v : values) payload += varint(v);
  return bytes_field(field, payload);
}
std::string floats(std::size_t n) {
  std::string s(4 * n, '\0');
  for (std::size_t i = 0; i < n; ++i) {
    const float v = 0.5f * static_cast<float>(i);
    std::memcpy(&s[4 * i], &v, 4);
  }
  return s;
}
std::string tensor(const std::string& name, int type, const std::vector<std::uint64_t>& dims, const std::string& data) {
  return (dims.empty() ? "" : packed_varints(1, dims)) + key(2, 0) + varint(type) + bytes_field(8, name) + data;
}
std::string graph_of(const std::string& fields) { return model_around(fields); }

TEST(OnnxTensors, WellFormedTensorsPass) {
  const std::string dims23 = packed_varints(1, {2, 3});
  const std::vector<std::string> graphs{
      bytes_field(5, tensor("w", 1, {2, 3}, bytes_field(4, floats(6)))),           // packed float_data
      bytes_field(5, tensor("w", 1, {2, 3}, bytes_field(9, floats(6)))),           // raw_data
      bytes_field(5, tensor("s", 1, {}, key(4, 5) + floats(1))),                   // a scalar, unpacked
      bytes_field(5, tensor("e", 1, {0, 4}, "")),                                  // no elements, no data
      bytes_field(5, tensor("i", 7, {3}, packed_varints(7, {1, 300, ~std::uint64_t{0}}))),  // int64, -1
      bytes_field(5, tensor("d", 11, {2}, key(10, 1) + std::string(8, '\0') + key(10, 1) + std::string(8, '\0'))),
      bytes_field(5, tensor("c", 14, {2}, bytes_field(4, floats(4)))),  // complex64: two floats each
      // A Constant node's value, and a tensor in a graph nested in an attribute.
      bytes_field(1, bytes_field(4, "Constant") + bytes_field(5, bytes_field(1, "value") +
                                                                 bytes_field(5, tensor("k", 1, {2}, bytes_field(4, floats(2)))))),
      bytes_field(1, bytes_field(5, bytes_field(6, bytes_field(5, tensor("n", 1, {1}, bytes_field(9, floats(1))))))),
  };
  for (const auto& g : graphs) EXPECT_NO_THROW(onnx_check_tensors(graph_of(g), "ok.onnx"));
}

TEST(OnnxTensors, TensorsThatDoNotHoldTheirDimsAreRefusedByName) {
  const auto refused = [](const std::string& graph) { return error_message([&] { onnx_check_tensors(graph_of(graph), "t.onnx"); }); };
  const auto has = [](const std::string& message, const std::string& part) {
    EXPECT_NE(message.find(part), std::string::npos) << message;
    EXPECT_NE(message.find("'t.onnx'"), std::string::npos) << message;
  };
  // What OpenCV's importer read past: fewer float_data values or raw bytes than the dims call for.
  has(refused(bytes_field(5, tensor("w", 1, {2, 3}, bytes_field(4, floats(5))))),
      "the tensor 'w' of the graph, initializer (float32, dims 2x3) holds 5 float_data values, not the 6");
  has(refused(bytes_field(5, tensor("w", 1, {2, 3}, bytes_field(9, floats(5))))), "holds 20 bytes of raw_data, not the 24");
  has(refused(bytes_field(5, tensor("w", 1, {2, 3}, bytes_field(4, floats(7))))), "holds 7 float_data values, not the 6");
  has(refused(bytes_field(5, tensor("w", 1, {4}, ""))), "holds 0 float_data values, not the 4");
  has(refused(bytes_field(5, tensor("w", 1, {~std::uint64_t{0}}, ""))), "a negative dimension (-1)");
  has(refused(bytes_field(5, tensor("w", 1, {1u << 20, 1u << 20, 1u << 20}, ""))), "more than 2^40 elements");
  has(refused(bytes_field(5, tensor("w", 99, {1}, ""))), "data_type 99, which is no ONNX element type");
  has(refused(bytes_field(5, tensor("w", 0, {1}, ""))), "data_type 0");
  has(refused(bytes_field(5, tensor("w", 1, {1}, key(14, 0) + varint(1)))), "external file");
  has(refused(bytes_field(5, tensor("w", 1, {1}, bytes_field(9, floats(1)) + bytes_field(4, floats(1))))),
      "holds its data twice");
  has(refused(bytes_field(5, tensor("w", 1, {1}, packed_varints(7, {1})))), "a field for another element type");
  has(refused(bytes_field(5, tensor("w", 1, {1}, bytes_field(4, std::string(6, '\0'))))), "not a multiple of 4");
  has(refused(bytes_field(5, tensor("w", 7, {1}, bytes_field(7, "\x80")))), "ends inside a varint");
  // Damage inside a nested message names the message its byte counts from.
  has(refused(bytes_field(5, key(2, 0))), "a varint runs past the end at byte 1 of a tensor");
  has(refused(bytes_field(1, key(4, 2) + varint(9))), "runs past the end at byte 2 of a node");
  // In a Constant node's attribute: a singular message field written twice is merged by protobuf
  // (dims 2 and 3 become 2x3 over 2 + 3 values), as OpenCV's parser sees it.
  const std::string twice = bytes_field(5, tensor("k", 1, {2}, bytes_field(4, floats(2)))) +
                            bytes_field(5, packed_varints(1, {3}) + bytes_field(4, floats(3)));
  has(refused(bytes_field(1, bytes_field(3, "c0") + bytes_field(5, bytes_field(1, "value") + twice))),
      "the tensor 'k' of the graph, node 'c0', attribute 'value' (float32, dims 2x3) holds 5 float_data values, not the 6");
  // Graphs nested in attributes without end.
  std::string nested = bytes_field(5, tensor("n", 1, {1}, bytes_field(4, floats(1))));
  for (int i = 0; i < 20; ++i) nested = bytes_field(1, bytes_field(5, bytes_field(6, nested)));
  has(refused(nested), "nested more than 16 deep");
}

// Seeded random tensors of every numeric type in every encoding, the element count right or off:
// accepted exactly when the data holds product(dims) elements.
TEST(OnnxTensors, AcceptedExactlyWhenTheDataHoldsTheDims) {
  struct Type { int code, bytes, field, per; };
  const Type types[] = {{1, 4, 4, 1}, {2, 1, 5, 1}, {6, 4, 5, 1}, {7, 8, 7, 1}, {9, 1, 5, 1},
                        {10, 2, 5, 1}, {11, 8, 10, 1}, {13, 8, 11, 1}, {14, 8, 4, 2}, {15, 16, 10, 2}};
  std::mt19937 rng(20261222);
  int accepted = 0, refused = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Type& t = types[rng() % (sizeof(types) / sizeof(types[0]))];
    std::vector<std::uint64_t> dims(rng() % 4);
    std::uint64_t n = 1;
    for (auto& d : dims) n *= (d = rng() % 5);
    const int off = rng() % 3 == 0 ? static_cast<int>(rng() % 5) - 2 : 0;
    const std::uint64_t held = std::max<std::int64_t>(0, static_cast<std::int64_t>(n) + off);
    std::string data;
    switch (rng() % 3) {
      case 0: data = held * t.bytes ? bytes_field(9, std::string(held * t.bytes, '\x01')) : ""; break;
      case 1: {  // packed
        const std::uint64_t values = held * t.per;
        if (!values) break;
        if (t.field == 4 || t.field == 10) data = bytes_field(t.field, std::string(values * (t.field == 4 ? 4 : 8), '\0'));
        else data = packed_varints(t.field, std::vector<std::uint64_t>(values, 129));
        break;
      }
      default:  // one value at a time
        for (std::uint64_t i = 0; i < held * t.per; ++i)
          data += t.field == 4 ? key(4, 5) + std::string(4, '\0')
                  : t.field == 10 ? key(10, 1) + std::string(8, '\0') : key(t.field, 0) + varint(i);
    }
    const std::string graph = graph_of(bytes_field(5, tensor("r", t.code, dims, data)));
    bool ok = true;
    try {
      onnx_check_tensors(graph, "r.onnx");
    } catch (const Error&) {
      ok = false;
    }
    EXPECT_EQ(ok, held == n) << "type " << t.code << ", " << n << " elements, " << held << " held";
    (ok ? accepted : refused) += 1;
  }
  EXPECT_GT(accepted, 200);
  EXPECT_GT(refused, 200);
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
  // A saga export whose initializer is shorter than its dims (what OpenCV's importer read past,
  // found by fuzz_onnx) is refused before OpenCV sees it.
  const std::string shipped = std::string(SAGA_TEST_FUZZ_CORPUS_DIR) + "/onnx/short_initializer.onnx";
  const std::string short_message = error_message([&] { OnnxPlanner::from_file(shipped); });
  EXPECT_NE(short_message.find("float_data values, not the"), std::string::npos) << short_message;
}

}  // namespace
}  // namespace saga::plan
