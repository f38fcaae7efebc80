#pragma once
// The key of a grid cell in the searches' hash maps: 21 bits per axis, so that cells within
// 2^20 of the origin on every axis (about 100 km at 0.1 m) have distinct keys.
#include <cstdint>

#include "saga/mapping/occupancy_map.hpp"

namespace saga::plan {

inline std::uint64_t cell_key(const mapping::Cell& c) {
  const auto u = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v + (1 << 20)) & 0x1FFFFFu); };
  return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z());
}

}  // namespace saga::plan
