#pragma once
// What saga export writes into an ONNX file beside the graph (docs/deployment.md): the model's
// architecture as the YAML every saga model file carries, read here without a protobuf library
// (ModelProto's metadata_props, field 14, are read from the wire format; everything else is
// skipped). OpenCV's DNN module, which runs the graph, has no access to them.
#include <map>
#include <string>

namespace saga::plan {

// Every metadata_props key and value of the ONNX model in `bytes`. Throws saga::Error naming
// `source` and what is wrong when the bytes are no ONNX ModelProto (truncated, a length beyond
// the end, a field of an impossible wire type) or hold a key twice.
std::map<std::string, std::string> onnx_metadata(const std::string& bytes, const std::string& source);

}  // namespace saga::plan
