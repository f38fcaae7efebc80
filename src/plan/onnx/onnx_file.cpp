#include "saga/plan/onnx/onnx_file.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "saga/core/error.hpp"

namespace saga::plan {

namespace {

// One field of a protobuf message as the wire format writes it.
struct Field {
  std::uint64_t number;
  int type;
  std::size_t begin, end;  // the payload of a length-delimited field (wire type 2)
  std::uint64_t value;     // the value of a varint field (wire type 0)
};

// A protobuf message's bytes, read field by field (the wire format: a varint key = field << 3 |
// wire type, then a varint, a fixed 64 or 32 bits, or a varint length and that many bytes).
class Wire {
 public:
  // `within` names the message `bytes` is, where it is not the whole file ("" for the file).
  Wire(std::string_view bytes, std::size_t begin, std::size_t end, const std::string& source, const char* within = "")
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

  // The next field.
  Field field() {
    const std::uint64_t key = varint();
    Field f{key >> 3, static_cast<int>(key & 7), 0, 0, 0};
    if (f.number == 0) fail("a field numbered 0");
    switch (f.type) {
      case 0: f.value = varint(); break;
      case 1: skip(8); break;
      case 5: skip(4); break;
      case 2: {
        const std::uint64_t n = varint();
        if (n > end_ - at_) fail("a length of " + std::to_string(n) + " bytes runs past the end");
        f.begin = at_;
        f.end = at_ + static_cast<std::size_t>(n);
        at_ = f.end;
        break;
      }
      default: fail("wire type " + std::to_string(f.type) + " (groups or no type at all)");
    }
    return f;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw error("'", source_, "' is not an ONNX model (", what, " at byte ", at_, *within_ ? " of " : "", within_,
                ")");
  }

 private:
  void skip(std::size_t n) {
    if (n > end_ - at_) fail("a fixed-size field runs past the end");
    at_ += n;
  }
  std::string_view b_;
  std::size_t at_, end_;
  const std::string& source_;
  const char* within_;
};

std::vector<Field> fields_of(std::string_view bytes, const std::string& source, const char* within) {
  std::vector<Field> out;
  Wire wire(bytes, 0, bytes.size(), source, within);
  while (!wire.done()) out.push_back(wire.field());
  return out;
}

std::string_view payload(std::string_view bytes, const Field& f) { return bytes.substr(f.begin, f.end - f.begin); }

// How often the length-delimited field `number` occurs.
std::size_t occurrences(const std::vector<Field>& fields, std::uint64_t number) {
  return static_cast<std::size_t>(
      std::count_if(fields.begin(), fields.end(), [&](const Field& f) { return f.number == number && f.type == 2; }));
}

// protobuf merges every occurrence of a singular message field into one message, which is the
// concatenation of their payloads: what OpenCV's parser sees.
std::string merged(std::string_view bytes, const std::vector<Field>& fields, std::uint64_t number) {
  std::string out;
  for (const auto& f : fields)
    if (f.number == number && f.type == 2) out += payload(bytes, f);
  return out;
}

// TensorProto's repeated fields that hold elements, by field number; `fixed` is the bytes of one
// float or double, 0 for varints (and for string_data, one length-delimited field per value).
struct TypedField {
  std::uint64_t number;
  const char* name;
  std::size_t fixed;
};
constexpr TypedField kFloatData{4, "float_data", 4}, kInt32Data{5, "int32_data", 0}, kStringData{6, "string_data", 0},
    kInt64Data{7, "int64_data", 0}, kDoubleData{10, "double_data", 8}, kUint64Data{11, "uint64_data", 0};
constexpr const TypedField* kTypedFields[] = {&kFloatData,  &kInt32Data,  &kStringData,
                                              &kInt64Data, &kDoubleData, &kUint64Data};

// ONNX TensorProto.DataType (ONNX's onnx.proto): the bytes of one element in raw_data and the
// repeated field that holds the elements otherwise, with how many of its values make one element.
struct DataType {
  const char* name;
  std::size_t bytes;
  const TypedField* field;
  std::size_t values_per_element;
};

const DataType* data_type(std::uint64_t code) {
  static const DataType types[] = {
      {"undefined", 0, nullptr, 0},          {"float32", 4, &kFloatData, 1},       {"uint8", 1, &kInt32Data, 1},
      {"int8", 1, &kInt32Data, 1},           {"uint16", 2, &kInt32Data, 1},        {"int16", 2, &kInt32Data, 1},
      {"int32", 4, &kInt32Data, 1},          {"int64", 8, &kInt64Data, 1},         {"string", 0, &kStringData, 1},
      {"bool", 1, &kInt32Data, 1},           {"float16", 2, &kInt32Data, 1},       {"double", 8, &kDoubleData, 1},
      {"uint32", 4, &kUint64Data, 1},        {"uint64", 8, &kUint64Data, 1},       {"complex64", 8, &kFloatData, 2},
      {"complex128", 16, &kDoubleData, 2},   {"bfloat16", 2, &kInt32Data, 1},      {"float8e4m3fn", 1, &kInt32Data, 1},
      {"float8e4m3fnuz", 1, &kInt32Data, 1}, {"float8e5m2", 1, &kInt32Data, 1},    {"float8e5m2fnuz", 1, &kInt32Data, 1}};
  if (code == 0 || code >= sizeof(types) / sizeof(types[0])) return nullptr;
  return &types[code];
}

// The values the repeated field `typed` holds over all its occurrences, packed (wire type 2) or
// one at a time.
std::size_t values_in(std::string_view bytes, const std::vector<Field>& fields, const TypedField& typed,
                      const std::string& tensor, const std::string& source) {
  if (typed.number == kStringData.number) return occurrences(fields, typed.number);
  const int single = typed.fixed == 4 ? 5 : typed.fixed == 8 ? 1 : 0;
  std::size_t n = 0;
  for (const auto& f : fields) {
    if (f.number != typed.number) continue;
    if (f.type == single) {
      ++n;
    } else if (f.type == 2) {
      const std::size_t length = f.end - f.begin;
      if (typed.fixed) {
        if (length % typed.fixed)
          throw error("'", source, "' is not an ONNX model (", tensor, "'s ", typed.name, " packs ", length,
                      " bytes, not a multiple of ", typed.fixed, ")");
        n += length / typed.fixed;
      } else {
        for (std::size_t i = f.begin; i < f.end; ++i)
          if (!(static_cast<unsigned char>(bytes[i]) & 0x80)) ++n;
        if (length && (static_cast<unsigned char>(bytes[f.end - 1]) & 0x80))
          throw error("'", source, "' is not an ONNX model (", tensor, "'s ", typed.name, " ends inside a varint)");
      }
    }
  }
  return n;
}

// A TensorProto must hold exactly the elements its dims call for: OpenCV's importer copies
// product(dims) elements out of float_data or raw_data without comparing the two, reading past
// the end of a short one.
void check_tensor(std::string_view t, const std::string& where, const std::string& source) {
  constexpr std::uint64_t kDims = 1, kDataType = 2, kName = 8, kRawData = 9, kDataLocation = 14;
  const auto fields = fields_of(t, source, "a tensor");
  std::string name = "(unnamed)";
  std::uint64_t type_code = 0, location = 0;
  bool has_raw = false;
  std::size_t raw_bytes = 0;
  std::vector<std::uint64_t> dims;
  for (const auto& f : fields) {
    if (f.number == kName && f.type == 2) name = payload(t, f);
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
  std::size_t typed = 0;
  for (const TypedField* field : kTypedFields) {
    const std::size_t count = values_in(t, fields, *field, tensor, source);
    if (field == type->field) typed = count;
    else if (count)
      throw error("'", source, "': ", tensor, " (", type->name, ") holds ", count, " ", field->name,
                  " values, a field for another element type");
  }
  const std::uint64_t want = n * type->values_per_element;
  if (has_raw) {
    if (type->bytes == 0) throw error("'", source, "': ", tensor, " holds strings in raw_data");
    if (typed)
      throw error("'", source, "': ", tensor, " holds its data twice, in raw_data and in ", type->field->name);
    if (raw_bytes != n * type->bytes)
      throw error("'", source, "': ", tensor, " (", type->name, ", dims ", shape, ") holds ", raw_bytes,
                  " bytes of raw_data, not the ", n * type->bytes, " its dims call for");
  } else if (typed != want) {
    throw error("'", source, "': ", tensor, " (", type->name, ", dims ", shape, ") holds ", typed, " ",
                type->field->name, " values, not the ", want, " its dims call for");
  }
}

void check_graph(std::string_view g, const std::string& where, const std::string& source, int depth);

// SparseTensorProto: values (1) and indices (2), each a tensor of its own.
void check_sparse(std::string_view s, const std::string& where, const std::string& source) {
  const auto fields = fields_of(s, source, "a sparse tensor");
  if (occurrences(fields, 1)) check_tensor(merged(s, fields, 1), where + " (values)", source);
  if (occurrences(fields, 2)) check_tensor(merged(s, fields, 2), where + " (indices)", source);
}

// AttributeProto: name (1), t (5), g (6), tensors (10), graphs (11), sparse_tensor (22),
// sparse_tensors (23).
void check_attribute(std::string_view a, const std::string& where, const std::string& source, int depth) {
  const auto fields = fields_of(a, source, "a node attribute");
  std::string name;
  for (const auto& f : fields)
    if (f.number == 1 && f.type == 2) name = payload(a, f);
  const std::string here = where + ", attribute '" + name + "'";
  if (occurrences(fields, 5)) check_tensor(merged(a, fields, 5), here, source);
  if (occurrences(fields, 6)) check_graph(merged(a, fields, 6), here, source, depth + 1);
  if (occurrences(fields, 22)) check_sparse(merged(a, fields, 22), here, source);
  for (const auto& f : fields) {
    if (f.type != 2) continue;
    if (f.number == 10) check_tensor(payload(a, f), here, source);
    if (f.number == 11) check_graph(payload(a, f), here, source, depth + 1);
    if (f.number == 23) check_sparse(payload(a, f), here, source);
  }
}

// GraphProto: node (1, NodeProto: name 3, attribute 5), initializer (5), sparse_initializer (15).
void check_graph(std::string_view g, const std::string& where, const std::string& source, int depth) {
  constexpr int kMaxDepth = 16;
  if (depth > kMaxDepth)
    throw error("'", source, "': graphs nested more than ", kMaxDepth, " deep in node attributes");
  const auto fields = fields_of(g, source, "a graph");
  for (const auto& f : fields) {
    if (f.type != 2) continue;
    if (f.number == 5) check_tensor(payload(g, f), where + ", initializer", source);
    if (f.number == 15) check_sparse(payload(g, f), where + ", sparse initializer", source);
    if (f.number == 1) {
      const std::string_view node = payload(g, f);
      const auto node_fields = fields_of(node, source, "a node");
      std::string name;
      for (const auto& n : node_fields)
        if (n.number == 3 && n.type == 2) name = payload(node, n);
      for (const auto& n : node_fields)
        if (n.number == 5 && n.type == 2) check_attribute(payload(node, n), where + ", node '" + name + "'", source, depth);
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
    const Field f = model.field();
    if (f.number == 7 && f.type == 2) graph = true;  // ModelProto.graph
    if (f.number != kMetadataProps) continue;
    if (f.type != 2) model.fail("metadata_props of wire type " + std::to_string(f.type));
    Wire entry(bytes, f.begin, f.end, source);
    std::string key, value;
    while (!entry.done()) {
      const Field e = entry.field();
      if ((e.number == kKey || e.number == kValue) && e.type == 2) (e.number == kKey ? key : value) = payload(bytes, e);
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
