#pragma once
// The message of the saga::Error a call throws, for tests that check what an error names.
#include <functional>
#include <string>

#include "saga/core/error.hpp"

namespace saga::testing {

// What `f` throws as saga::Error, or "" when it throws none.
inline std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return std::string();
}

}  // namespace saga::testing
