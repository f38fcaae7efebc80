#pragma once
// NumPy's .npy format 1.0 (magic, header length, a Python dict literal padded to 64 bytes, raw
// little-endian data), for the tools that hand tensors to the PyTorch twin (perf/pytorch/).
#include <torch/torch.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "saga/core/error.hpp"

namespace saga::testing {

// float32 and int64 tensors as they are, anything else as float64.
inline void write_npy(const std::string& path, const torch::Tensor& t) {
  const torch::ScalarType type =
      t.scalar_type() == torch::kFloat32 || t.scalar_type() == torch::kInt64 ? t.scalar_type() : torch::kFloat64;
  const auto c = t.detach().to(torch::kCPU).to(type).contiguous();
  std::ostringstream shape;
  shape << "(";
  for (int64_t d = 0; d < c.dim(); ++d) shape << c.size(d) << (c.dim() == 1 || d + 1 < c.dim() ? ", " : "");
  shape << ")";
  const char* descr = type == torch::kFloat32 ? "<f4" : type == torch::kInt64 ? "<i8" : "<f8";
  std::string header = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': " + shape.str() + ", }";
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream f(path, std::ios::binary);
  f.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char le[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  f.write(le, 2);
  f << header;
  f.write(static_cast<const char*>(c.data_ptr()), static_cast<std::streamsize>(c.numel() * c.element_size()));
  if (!f) throw Error("cannot write " + path);
}

}  // namespace saga::testing
