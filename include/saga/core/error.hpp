#pragma once
// The one exception type of the project: invalid input or configuration. The message names the
// value that was wrong and what was expected. Expected outcomes inside loops use status enums.
#include <sstream>
#include <stdexcept>
#include <string>

namespace saga {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

namespace detail {
inline void append(std::ostringstream&) {}
template <typename T, typename... Rest>
void append(std::ostringstream& os, const T& first, const Rest&... rest) {
  os << first;
  append(os, rest...);
}
}  // namespace detail

// Builds a message from its parts: throw saga::error("radius ", r, " must be > 0").
template <typename... Parts>
Error error(const Parts&... parts) {
  std::ostringstream os;
  os.precision(10);
  detail::append(os, parts...);
  return Error(os.str());
}

// A setting within [lo, hi] (NaN is not): else "PREFIXKEY must be in [lo, hi]UNIT, got V".
inline void require_in_range(const std::string& prefix, const char* key, double v, double lo, double hi,
                             const char* unit = "") {
  if (!(v >= lo && v <= hi)) throw error(prefix, key, " must be in [", lo, ", ", hi, "]", unit, ", got ", v);
}

// Returns the version of the library, e.g. "0.1.0".
const char* version();

}  // namespace saga
