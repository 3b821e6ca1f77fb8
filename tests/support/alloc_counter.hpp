#pragma once
// Allocation-counting harness: include this header in exactly ONE translation unit of a test
// executable. It interposes the C allocator (malloc, calloc, realloc, posix_memalign,
// aligned_alloc; glibc) and replaces the global operator new, so that both C++ `new` and
// Eigen's heap allocations (which go through std::malloc) are counted. A test proves that a
// region (an observer's or controller's step()) allocates nothing:
//
//   dobc_test::AllocGuard g;   // starts counting
//   obs.step(dt, u, y);
//   CHECK(g.count() == 0);
#include <atomic>
#include <cstddef>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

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
