#include "saga/core/allocator.hpp"

#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace saga {

bool keep_freed_memory() {
#if defined(__GLIBC__)
  static const bool applied = [] {
    bool ok = true;
    if (!std::getenv("MALLOC_MMAP_THRESHOLD_")) ok = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1 && ok;
    if (!std::getenv("MALLOC_TRIM_THRESHOLD_")) ok = mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024) == 1 && ok;
    return ok;
  }();
  return applied;
#else
  return false;
#endif
}

}  // namespace saga
