#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "saga/core/allocator.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace saga {
namespace {

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SAGA_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define SAGA_UNDER_ASAN 1
#endif

TEST(Allocator, FreedLargeBuffersStayInTheHeap) {
#if defined(SAGA_UNDER_ASAN)
  GTEST_SKIP() << "AddressSanitizer replaces glibc's allocator, whose settings this tests";
#endif
#if defined(__GLIBC__)
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") || std::getenv("MALLOC_TRIM_THRESHOLD_"))
    GTEST_SKIP() << "the user's allocator settings win";
  ASSERT_TRUE(keep_freed_memory());
  EXPECT_TRUE(keep_freed_memory());  // idempotent
  // An 8 MiB block, the size of a batch-16 activation, comes from the heap, not from mmap, and
  // its memory stays in the heap once freed (glibc's defaults would unmap it).
  const std::size_t size = 8u << 20;
  const struct mallinfo2 before = mallinfo2();
  char* volatile block = static_cast<char*>(std::malloc(size));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, size);
  EXPECT_EQ(mallinfo2().hblkhd, before.hblkhd) << "the block was mapped";
  std::free(block);
  EXPECT_GE(mallinfo2().fordblks, size) << "the freed block went back to the system";
#else
  EXPECT_FALSE(keep_freed_memory());
#endif
}

}  // namespace
}  // namespace saga
