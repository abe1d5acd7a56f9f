#pragma once
// Counts heap allocations in this test binary (include from exactly one translation unit; the
// per-folder allocation_counter.h headers bring it into their test namespaces).
// Not a mock: it observes the real allocator so a test can assert a hot path makes none.
// Both the global operator new and the C allocator (Eigen allocates with malloc, not new) are
// replaced by counting wrappers around glibc's __libc_malloc family. Under AddressSanitizer (the
// asan preset), whose allocator must serve every allocation, the sanitizer's malloc hook counts
// instead: it runs for malloc, calloc, realloc, the aligned forms and operator new alike.

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

// Eigen pulls in <mm_malloc.h>, whose posix_memalign declaration must come before the
// definition below (else GCC reports a different exception specifier).
#include <Eigen/Core>

namespace dac::test_support {
inline std::atomic<long> g_allocations{0};
/// Heap allocations made while running f.
template <typename F>
long CountAllocations(F&& f) {
  const long before = g_allocations.load();
  f();
  return g_allocations.load() - before;
}
}  // namespace dac::test_support

#if defined(__SANITIZE_ADDRESS__)

extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace dac::test_support::internal {
inline void CountAllocation(const volatile void*, std::size_t) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
inline void IgnoreFree(const volatile void*) {}
inline const int kHooksInstalled =
    __sanitizer_install_malloc_and_free_hooks(&CountAllocation, &IgnoreFree);
}  // namespace dac::test_support::internal

#else

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}

extern "C" {
void* malloc(std::size_t size) {
  dac::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  dac::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  dac::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  dac::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  dac::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  dac::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, size);
  return *out == nullptr ? 12 /* ENOMEM */ : 0;
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t size) {
  if (void* p = malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }

#endif  // __SANITIZE_ADDRESS__
