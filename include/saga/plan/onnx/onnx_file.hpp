#pragma once
// What saga export writes into an ONNX file beside the graph (docs/deployment.md): the model's
// architecture as the YAML every saga model file carries, read here without a protobuf library
// (ModelProto's metadata_props, field 14, are read from the wire format; everything else is
// skipped). OpenCV's DNN module, which runs the graph, has no access to them. And, read the same
// way, the check of the graph's tensors that OpenCV's importer does not make.
#include <map>
#include <string>

namespace saga::plan {

// Every metadata_props key and value of the ONNX model in `bytes`. Throws saga::Error naming
// `source` and what is wrong when the bytes are no ONNX ModelProto (truncated, a length beyond
// the end, a field of an impossible wire type) or hold a key twice.
std::map<std::string, std::string> onnx_metadata(const std::string& bytes, const std::string& source);

// Checks every tensor of the model's graph (initializers, tensors in node attributes, and those of
// graphs nested in attributes) before OpenCV reads it: a known element type, data in the file (no
// external data), non-negative dims, and exactly the elements its dims call for in raw_data or in
// the one typed field of its type. OpenCV's ONNX importer trusts the dims and copies that many
// elements, reading past the end of a shorter field. Throws saga::Error naming `source`, the
// tensor and what it holds against what its dims call for.
void onnx_check_tensors(const std::string& bytes, const std::string& source);

}  // namespace saga::plan
