#pragma once
// Allocation-counting harness: include this header in exactly ONE translation unit of a test
// executable. It counts every heap allocation of the process -- malloc, calloc, realloc,
// posix_memalign, aligned_alloc and the global operator new (C++ `new` and Eigen's heap
// allocations, which go through std::malloc) -- so that a test can prove that a region (an
// observer's or controller's step()) allocates nothing:
//
//   dobc_test::AllocGuard g;   // starts counting
//   obs.step(dt, u, y);
//   CHECK(g.count() == 0);
//
// How it counts, without switching a sanitizer off:
//  - Under AddressSanitizer (scripts/run-sanitizers.sh, preset "sanitize"), nothing is
//    replaced: the counter is the sanitizer allocator's own hook,
//    __sanitizer_install_malloc_and_free_hooks, which sees every allocation made through ASan's
//    malloc/new interceptors. ASan's heap-buffer-overflow, use-after-free, new/delete-mismatch
//    and leak checks all stay on.
//  - Otherwise the C allocator (glibc) and the global operator new/delete are interposed and
//    forward to glibc's __libc_* functions.
// Either way the same calls are counted; frees are not counted.
#include <atomic>
#include <cstddef>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define DOBC_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DOBC_TEST_ASAN 1
#endif
#endif

namespace dobc_test {
inline std::atomic<long>& alloc_count() {
  static std::atomic<long> n{0};
  return n;
}
struct AllocGuard {
  long start = alloc_count().load();
  long count() const { return alloc_count().load() - start; }
};
}  // namespace dobc_test

#if defined(DOBC_TEST_ASAN)
#if __has_include(<sanitizer/allocator_interface.h>)
#include <sanitizer/allocator_interface.h>
#else
// the declaration of the sanitizer runtime's interface (compiler-rt / libsanitizer), for
// toolchains that do not ship the header
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));
#endif

namespace dobc_test {
namespace detail {
inline void count_malloc(const volatile void*, std::size_t) {
  alloc_count().fetch_add(1, std::memory_order_relaxed);
}
inline void ignore_free(const volatile void*) {}
// installed before main(): the sanitizer runtime is initialised before any static constructor
inline const int installed = __sanitizer_install_malloc_and_free_hooks(&count_malloc, &ignore_free);
}  // namespace detail
}  // namespace dobc_test

#else

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

extern "C" {
void* malloc(std::size_t n) {
  dobc_test::alloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  dobc_test::alloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  dobc_test::alloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  dobc_test::alloc_count().fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(align, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  dobc_test::alloc_count().fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(align, n);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) {
  if (void* p = malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }

#endif
