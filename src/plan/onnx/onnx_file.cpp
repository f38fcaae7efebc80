#include "saga/plan/onnx/onnx_file.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "saga/core/error.hpp"

namespace saga::plan {

namespace {

// A protobuf message's bytes, read field by field (the wire format: a varint key = field << 3 |
// wire type, then a varint, a fixed 64 or 32 bits, or a varint length and that many bytes).
class Wire {
 public:
  // `within` names the message `bytes` is, where it is not the whole file ("" for the file).
  Wire(const std::string& bytes, std::size_t begin, std::size_t end, const std::string& source,
       const char* within = "")
      : b_(bytes), at_(begin), end_(end), source_(source), within_(within) {}
  bool done() const { return at_ >= end_; }

  std::uint64_t varint() {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (at_ >= end_) fail("a varint runs past the end");
      const auto byte = static_cast<unsigned char>(b_[at_++]);
      v |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return v;
    }
    fail("a varint is longer than 10 bytes");
  }

  // The next field: its number and wire type; for wire type 2 (bytes) `begin`/`end` bound them.
  void field(std::uint64_t& number, int& type, std::size_t& begin, std::size_t& end) {
    const std::uint64_t key = varint();
    number = key >> 3;
    type = static_cast<int>(key & 7);
    if (number == 0) fail("a field numbered 0");
    switch (type) {
      case 0: value_ = varint(); break;
      case 1: skip(8); break;
      case 5: skip(4); break;
      case 2: {
        const std::uint64_t n = varint();
        if (n > end_ - at_) fail("a length of " + std::to_string(n) + " bytes runs past the end");
        begin = at_;
        end = at_ + static_cast<std::size_t>(n);
        at_ = end;
        break;
      }
      default: fail("wire type " + std::to_string(type) + " (groups or no type at all)");
    }
  }

  // The value of the last varint field that field() read.
  std::uint64_t value() const { return value_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw error("'", source_, "' is not an ONNX model (", what, " at byte ", at_, *within_ ? " of " : "", within_,
                ")");
  }

 private:
  void skip(std::size_t n) {
    if (n > end_ - at_) fail("a fixed-size field runs past the end");
    at_ += n;
  }
  const std::string& b_;
  std::size_t at_, end_;
  const std::string& source_;
  const char* within_;
  std::uint64_t value_ = 0;
};

// The wire fields of one message, in the order they are written.
struct Field {
  std::uint64_t number;
  int type;
  std::size_t begin, end;  // the payload of a length-delimited field
  std::uint64_t value;     // the value of a varint field
};

std::vector<Field> fields_of(const std::string& bytes, const std::string& source, const char* within) {
  std::vector<Field> out;
  Wire wire(bytes, 0, bytes.size(), source, within);
  while (!wire.done()) {
    Field f{0, 0, 0, 0, 0};
    wire.field(f.number, f.type, f.begin, f.end);
    f.value = wire.value();
    out.push_back(f);
  }
  return out;
}

// protobuf merges every occurrence of a singular message field into one message, which is the
// concatenation of their payloads: what OpenCV's parser sees.
std::string merged(const std::string& bytes, const std::vector<Field>& fields, std::uint64_t number) {
  std::string out;
  for (const auto& f : fields)
    if (f.number == number && f.type == 2) out.append(bytes, f.begin, f.end - f.begin);
  return out;
}

// ONNX TensorProto.DataType: the bytes of one element in raw_data and the repeated field that
// holds the elements otherwise (ONNX's onnx.proto), with how many of its values make one element.
struct DataType {
  const char* name;
  std::size_t bytes;
  std::uint64_t field;  // float_data 4, int32_data 5, string_data 6, int64_data 7, double_data 10, uint64_data 11
  std::size_t values_per_element;
};

const DataType* data_type(std::uint64_t code) {
  static const DataType types[] = {
      {"undefined", 0, 0, 0},   {"float32", 4, 4, 1},  {"uint8", 1, 5, 1},       {"int8", 1, 5, 1},
      {"uint16", 2, 5, 1},      {"int16", 2, 5, 1},    {"int32", 4, 5, 1},       {"int64", 8, 7, 1},
      {"string", 0, 6, 1},      {"bool", 1, 5, 1},     {"float16", 2, 5, 1},     {"double", 8, 10, 1},
      {"uint32", 4, 11, 1},     {"uint64", 8, 11, 1},  {"complex64", 8, 4, 2},   {"complex128", 16, 10, 2},
      {"bfloat16", 2, 5, 1},    {"float8e4m3fn", 1, 5, 1}, {"float8e4m3fnuz", 1, 5, 1}, {"float8e5m2", 1, 5, 1},
      {"float8e5m2fnuz", 1, 5, 1}};
  if (code == 0 || code >= sizeof(types) / sizeof(types[0])) return nullptr;
  return &types[code];
}

// The values a repeated scalar field holds over all its occurrences, packed (wire type 2) or one
// at a time; `fixed` is the bytes of one value for float and double, 0 for varints.
std::size_t repeated_count(const std::string& bytes, const std::vector<Field>& fields, std::uint64_t number,
                           std::size_t fixed, const std::string& what, const std::string& source) {
  const int single = fixed == 4 ? 5 : fixed == 8 ? 1 : 0;
  std::size_t n = 0;
  for (const auto& f : fields) {
    if (f.number != number) continue;
    if (f.type == single) {
      ++n;
    } else if (f.type == 2) {
      const std::size_t length = f.end - f.begin;
      if (fixed) {
        if (length % fixed)
          throw error("'", source, "' is not an ONNX model (", what, " packs ", length, " bytes, not a multiple of ",
                      fixed, ")");
        n += length / fixed;
      } else {
        for (std::size_t i = f.begin; i < f.end; ++i)
          if (!(static_cast<unsigned char>(bytes[i]) & 0x80)) ++n;
        if (length && (static_cast<unsigned char>(bytes[f.end - 1]) & 0x80))
          throw error("'", source, "' is not an ONNX model (", what, " ends inside a varint)");
      }
    }
  }
  return n;
}

// A TensorProto must hold exactly the elements its dims call for: OpenCV's importer copies
// product(dims) elements out of float_data or raw_data without comparing the two, reading past
// the end of a short one.
void check_tensor(const std::string& t, const std::string& where, const std::string& source) {
  constexpr std::uint64_t kDims = 1, kDataType = 2, kName = 8, kRawData = 9, kDataLocation = 14;
  const auto fields = fields_of(t, source, "a tensor");
  std::string name = "(unnamed)";
  std::uint64_t type_code = 0, location = 0;
  bool has_raw = false;
  std::size_t raw_bytes = 0;
  std::vector<std::uint64_t> dims;
  for (const auto& f : fields) {
    if (f.number == kName && f.type == 2) name = t.substr(f.begin, f.end - f.begin);
    if (f.number == kDataType && f.type == 0) type_code = f.value;
    if (f.number == kDataLocation && f.type == 0) location = f.value;
    if (f.number == kRawData && f.type == 2) has_raw = true, raw_bytes = f.end - f.begin;
    if (f.number == kDims && f.type == 0) dims.push_back(f.value);
    if (f.number == kDims && f.type == 2) {
      Wire packed(t, f.begin, f.end, source, "a tensor");
      while (!packed.done()) dims.push_back(packed.varint());
    }
  }
  const std::string tensor = "the tensor '" + name + "' of " + where;
  const DataType* type = data_type(type_code);
  if (!type)
    throw error("'", source, "': ", tensor, " has data_type ", type_code, ", which is no ONNX element type (1 to 20)");
  if (location == 1)
    throw error("'", source, "': ", tensor, " keeps its data in an external file; saga export writes every tensor "
                "into the model file");
  // The element count, refused past 2^40 (a terabyte of floats: no file holds it) or negative.
  constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 40;
  std::uint64_t n = 1;
  std::string shape;
  for (const auto d : dims) {
    if (d > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      throw error("'", source, "': ", tensor, " has a negative dimension (", static_cast<std::int64_t>(d), ")");
    shape += (shape.empty() ? "" : "x") + std::to_string(d);
    if (d && n > kMaxElements / d)
      throw error("'", source, "': ", tensor, " has dims ", shape, "..., more than 2^40 elements");
    n *= d;
  }
  if (shape.empty()) shape = "scalar";
  const char* field_names[] = {"", "", "", "", "float_data", "int32_data", "string_data", "int64_data", "", "",
                               "double_data", "uint64_data"};
  std::size_t typed = 0;
  for (const std::uint64_t number : {4, 5, 6, 7, 10, 11}) {
    const std::size_t fixed = number == 4 ? 4 : number == 10 ? 8 : 0;
    const std::size_t count = number == 6 ? static_cast<std::size_t>(std::count_if(
                                                fields.begin(), fields.end(),
                                                [](const Field& f) { return f.number == 6 && f.type == 2; }))
                                          : repeated_count(t, fields, number, fixed, tensor + "'s " +
                                                           field_names[number], source);
    if (number == type->field) typed = count;
    else if (count)
      throw error("'", source, "': ", tensor, " (", type->name, ") holds ", count, " ", field_names[number],
                  " values, a field for another element type");
  }
  const std::uint64_t want = n * type->values_per_element;
  if (has_raw) {
    if (type->bytes == 0) throw error("'", source, "': ", tensor, " holds strings in raw_data");
    if (typed)
      throw error("'", source, "': ", tensor, " holds its data twice, in raw_data and in ",
                  field_names[type->field]);
    if (raw_bytes != n * type->bytes)
      throw error("'", source, "': ", tensor, " (", type->name, ", dims ", shape, ") holds ", raw_bytes,
                  " bytes of raw_data, not the ", n * type->bytes, " its dims call for");
  } else if (typed != want) {
    throw error("'", source, "': ", tensor, " (", type->name, ", dims ", shape, ") holds ", typed, " ",
                field_names[type->field], " values, not the ", want, " its dims call for");
  }
}

void check_graph(const std::string& g, const std::string& where, const std::string& source, int depth);

// SparseTensorProto: values (1) and indices (2), each a tensor of its own.
void check_sparse(const std::string& s, const std::string& where, const std::string& source) {
  const auto fields = fields_of(s, source, "a sparse tensor");
  for (const std::uint64_t number : {1, 2})
    if (std::any_of(fields.begin(), fields.end(), [&](const Field& f) { return f.number == number && f.type == 2; }))
      check_tensor(merged(s, fields, number), where + (number == 1 ? " (values)" : " (indices)"), source);
}

// AttributeProto: t (5), g (6), tensors (10), graphs (11), sparse_tensor (22), sparse_tensors (23).
void check_attribute(const std::string& a, const std::string& where, const std::string& source, int depth) {
  const auto fields = fields_of(a, source, "a node attribute");
  std::string name;
  for (const auto& f : fields)
    if (f.number == 1 && f.type == 2) name = a.substr(f.begin, f.end - f.begin);
  const std::string here = where + ", attribute '" + name + "'";
  const auto present = [&](std::uint64_t number) {
    return std::any_of(fields.begin(), fields.end(), [&](const Field& f) { return f.number == number && f.type == 2; });
  };
  if (present(5)) check_tensor(merged(a, fields, 5), here, source);
  if (present(6)) check_graph(merged(a, fields, 6), here, source, depth + 1);
  if (present(22)) check_sparse(merged(a, fields, 22), here, source);
  for (const auto& f : fields) {
    if (f.type != 2) continue;
    const std::string payload = a.substr(f.begin, f.end - f.begin);
    if (f.number == 10) check_tensor(payload, here, source);
    if (f.number == 11) check_graph(payload, here, source, depth + 1);
    if (f.number == 23) check_sparse(payload, here, source);
  }
}

// GraphProto: node (1, NodeProto: name 3, attribute 5), initializer (5), sparse_initializer (15).
void check_graph(const std::string& g, const std::string& where, const std::string& source, int depth) {
  constexpr int kMaxDepth = 16;
  if (depth > kMaxDepth)
    throw error("'", source, "': graphs nested more than ", kMaxDepth, " deep in node attributes");
  const auto fields = fields_of(g, source, "a graph");
  for (const auto& f : fields) {
    if (f.type != 2) continue;
    const std::string payload = g.substr(f.begin, f.end - f.begin);
    if (f.number == 5) check_tensor(payload, where + ", initializer", source);
    if (f.number == 15) check_sparse(payload, where + ", sparse initializer", source);
    if (f.number == 1) {
      const auto node = fields_of(payload, source, "a node");
      std::string name;
      for (const auto& n : node)
        if (n.number == 3 && n.type == 2) name = payload.substr(n.begin, n.end - n.begin);
      for (const auto& n : node)
        if (n.number == 5 && n.type == 2)
          check_attribute(payload.substr(n.begin, n.end - n.begin), where + ", node '" + name + "'", source, depth);
    }
  }
}

}  // namespace

std::map<std::string, std::string> onnx_metadata(const std::string& bytes, const std::string& source) {
  constexpr std::uint64_t kMetadataProps = 14, kKey = 1, kValue = 2;
  std::map<std::string, std::string> out;
  Wire model(bytes, 0, bytes.size(), source);
  if (model.done()) model.fail("an empty file");
  bool graph = false;
  while (!model.done()) {
    std::uint64_t number = 0;
    int type = 0;
    std::size_t begin = 0, end = 0;
    model.field(number, type, begin, end);
    if (number == 7 && type == 2) graph = true;  // ModelProto.graph
    if (number != kMetadataProps) continue;
    if (type != 2) model.fail("metadata_props of wire type " + std::to_string(type));
    Wire entry(bytes, begin, end, source);
    std::string key, value;
    while (!entry.done()) {
      std::uint64_t n = 0;
      int t = 0;
      std::size_t b = 0, e = 0;
      entry.field(n, t, b, e);
      if ((n == kKey || n == kValue) && t == 2) (n == kKey ? key : value) = bytes.substr(b, e - b);
    }
    if (!out.emplace(key, value).second) throw error("'", source, "': the ONNX metadata key '", key, "' appears twice");
  }
  if (!graph) model.fail("no graph");
  return out;
}

void onnx_check_tensors(const std::string& bytes, const std::string& source) {
  const auto fields = fields_of(bytes, source, "");
  check_graph(merged(bytes, fields, 7), "the graph", source, 0);
}

}  // namespace saga::plan
