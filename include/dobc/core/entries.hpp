#pragma once
/// @file
/// Entry-by-entry helpers of the per-sample paths of small fixed-size components (the
/// integrators' stages, the runner's stacked state, LinearEso's step, the composite's command).
///
/// Why entry by entry: a small fixed-size Eigen vector is read and written with SIMD packets,
/// and GCC's basic-block vectorizer (-O3, and -O2 since GCC 12) packs neighbouring scalar
/// stores into one wider store. A value stored as part of a wider store and then loaded on its
/// own, or stored on its own and loaded as part of a wider load, is not forwarded from the
/// store buffer at the cost of an ordinary store and load: on the x86-64 host of
/// docs/benchmarks.md a store and a load of the same width cost about 9 cycles on a dependency
/// chain (on the stack, with the CPU's memory renaming, nothing), a 16-byte store read back as
/// 8 bytes about 11 more. Those pairs sat on the dependency chain of the README's ADRC loop
/// (the ESO's candidate, the composite's command read by the loop): docs/benchmarks.md,
/// issue 29 (a). Loops unrolled at compile time (for_entries) also let the compiler keep a
/// small local vector in registers: an aggregate indexed by a run-time loop variable, or
/// written on two paths that merge, otherwise lives in memory.
#include <cstddef>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/traits.hpp"

namespace dobc {
namespace detail {

/// f(0), f(1), ..., f(N - 1), unrolled at compile time (no loop left for the optimiser to
/// keep or vectorise).
template <class F, std::size_t... I>
DOBC_ALWAYS_INLINE inline void for_each_entry(F& f, std::index_sequence<I...>) {
  (f(static_cast<int>(I)), ...);
}
/// f(0), ..., f(n - 1), unrolled at compile time (for_each_entry over n entries).
template <int n, class F>
DOBC_ALWAYS_INLINE inline void for_entries(F&& f) {
  for_each_entry(f, std::make_index_sequence<static_cast<std::size_t>(n)>());
}

/// dst(od + i) = src(os + i) for i < n (fixed n): entry by entry in a loop unrolled at compile
/// time for n <= 8, else as fixed-size segments. A plain copy (the same bits); at -O2 GCC
/// called Eigen's assignment loop for each small fixed-size segment of the runner's stacked
/// state (8 calls per RK4 step of the Chapter 1 loop, and 2 more per recorded sample).
template <int n, class D, class Src>
DOBC_ALWAYS_INLINE inline void copy_entries(D& dst, Eigen::Index od, const Src& src, Eigen::Index os) {
  if constexpr (n > 0 && n <= 8) {
    auto entry = [&](int i) DOBC_ALWAYS_INLINE { dst.coeffRef(od + i) = src.coeff(os + i); };
    for_each_entry(entry, std::make_index_sequence<n>());
  } else if constexpr (n > 8) {
    dst.template segment<n>(od) = src.template segment<n>(os);
  }
}

/// dst = v as a store of its own: an empty asm statement (no instruction) reads dst right
/// after the store, so that the basic-block vectorizer cannot merge it with the store of a
/// neighbouring member into one wider store (file comment). For a member that another
/// component loads next, on its own (the composite's command, which the loop reads). Other
/// compilers: the plain store.
template <class S>
DOBC_ALWAYS_INLINE inline void store_scalar(S& dst, S v) noexcept {
  dst = v;
#if defined(__GNUC__) || defined(__clang__)
  __asm__("" : : "m"(dst));
#endif
}

}  // namespace detail
}  // namespace dobc
