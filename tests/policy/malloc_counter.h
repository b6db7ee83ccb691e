#pragma once
// Counts heap allocations of the calling thread while armed, by interposing glibc's malloc
// family in the test executable (Eigen allocates through std::malloc, operator new too).
// Include in exactly one translation unit of a test executable.
//
// Under AddressSanitizer, which owns malloc itself, nothing is interposed (interposing makes
// ASan abort: "CHECK failed: asan_posix.cpp … tsd_key_inited") and kCountsAllocations is false:
// the allocation tests skip, saying so.

#include <cstddef>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)  // clang's spelling of GCC's __SANITIZE_ADDRESS__
#define PERCH_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(PERCH_ASAN)
#define PERCH_COUNTS_ALLOCATIONS 0
#else
#define PERCH_COUNTS_ALLOCATIONS 1
#endif

extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t n, std::size_t size);
extern "C" void* __libc_realloc(void* p, std::size_t size);
extern "C" void* __libc_memalign(std::size_t alignment, std::size_t size);

namespace perch::policy::testing {
inline constexpr bool kCountsAllocations = PERCH_COUNTS_ALLOCATIONS != 0;
inline thread_local bool malloc_armed = false;
inline thread_local long malloc_count = 0;

/// Allocations made by the calling thread while f() runs.
template <class F>
long count_allocations(F&& f) {
  malloc_count = 0;
  malloc_armed = true;
  f();
  malloc_armed = false;
  return malloc_count;
}
}  // namespace perch::policy::testing

#if PERCH_COUNTS_ALLOCATIONS
extern "C" void* malloc(std::size_t size) {
  if (perch::policy::testing::malloc_armed) ++perch::policy::testing::malloc_count;
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  if (perch::policy::testing::malloc_armed) ++perch::policy::testing::malloc_count;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  if (perch::policy::testing::malloc_armed) ++perch::policy::testing::malloc_count;
  return __libc_realloc(p, size);
}
extern "C" int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (perch::policy::testing::malloc_armed) ++perch::policy::testing::malloc_count;
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
#endif  // PERCH_COUNTS_ALLOCATIONS
