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
#include <type_traits>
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

/// Whether small_product() writes out `out (+)= M v` for these types: M a plain fixed-size
/// column-major matrix with at most 8 rows and 4 columns, v a plain fixed-size vector, out a
/// plain fixed-size vector, all of one scalar, a product Eigen evaluates coefficient-wise
/// (its small-size lazy product; a 1 x n row times a vector only for n <= 2, whose sum has one
/// order), and an assignment Eigen unrolls completely with a known split of its rows between
/// SIMD packets and scalars. Otherwise small_product() is Eigen's product itself.
/// A target with fused multiply-add (x86 FMA, -march=native; an FPU that GCC contracts a * b + c
/// on, as __FP_FAST_FMA / __FP_FAST_FMAF say) takes Eigen's product: where Eigen fuses and
/// where the compiler contracts the written-out sum are not the same.
#if defined(EIGEN_VECTORIZE_FMA) || defined(__FMA__) || defined(__FP_FAST_FMA) || \
    defined(__FP_FAST_FMAF)
inline constexpr bool small_product_written_out = false;
#else
inline constexpr bool small_product_written_out = true;
#endif
template <class DO, class DM, class DV>
struct SmallProductOrder {
  using S = typename DM::Scalar;
  static constexpr int R = DM::RowsAtCompileTime, C = DM::ColsAtCompileTime;
  static constexpr bool plain =
      small_product_written_out && std::is_same<DM, Eigen::Matrix<S, R, C>>::value && R != Eigen::Dynamic &&
      C != Eigen::Dynamic && R >= 1 && R <= 8 && C >= 1 && C <= 4 &&
      std::is_same<DV, Eigen::Matrix<S, C, 1>>::value &&
      std::is_same<DO, Eigen::Matrix<S, R, 1>>::value;
  static constexpr int packet_rows() {
    if constexpr (!plain) {
      return -1;
    } else if constexpr (R == 1) {
      return C <= 2 ? 0 : -1;  // Eigen's inner product: its sum's order for n <= 2 only
    } else {
      using Lazy = Eigen::Product<DM, DV, Eigen::LazyProduct>;
      // what Eigen's small product runs: a restricted-packet assignment (MaxPacketSize 4) of
      // the lazy product (ProductEvaluators.h, call_restricted_packet_assignment_no_alias)
      using Traits = Eigen::internal::copy_using_evaluator_traits<
          Eigen::internal::evaluator<DO>, Eigen::internal::evaluator<Lazy>,
          Eigen::internal::add_assign_op<S, S>, 4>;
      constexpr int t = Traits::Traversal;
      constexpr int p = Eigen::internal::unpacket_traits<typename Traits::PacketType>::size;
      constexpr int kind = Eigen::internal::product_type<DM, DV>::value;
      if (kind != int(Eigen::CoeffBasedProductMode) && C != 1) return -1;
      if (int(Traits::Unrolling) != int(Eigen::CompleteUnrolling)) return -1;
      int rows = -1;
      if (t == int(Eigen::LinearVectorizedTraversal)) rows = (R / p) * p;
      else if (t == int(Eigen::InnerVectorizedTraversal)) rows = R;
      else if (t == int(Eigen::DefaultTraversal) || t == int(Eigen::LinearTraversal)) rows = 0;
      // more than one row after the packets (AVX's 4-double packets, 6 or 7 rows): Eigen's
      // order there was not reproduced (its product is used)
      if (rows > 0 && R - rows > 1 && C > 2) return -1;
      return rows;
    }
  }
};
// Eigen's order of a scalar sum of the coefficient path (redux_novec_unroller): the first
// half, then the second, added.
template <int Start, int Len, class F>
DOBC_ALWAYS_INLINE inline auto halves_sum(F& term) {
  if constexpr (Len == 1) {
    return term(Start);
  } else {
    constexpr int h = Len / 2;
    const auto a = halves_sum<Start, h>(term);
    return a + halves_sum<Start + h, Len - h>(term);
  }
}

/// out = M v (Accumulate false) or out += M v (true) for small fixed sizes, written out entry
/// by entry in loops unrolled at compile time, in the order of Eigen's own product (the same
/// bits: SmallProductOrder; tests/test_small_product.cpp compares every shape with Eigen's):
/// the rows Eigen computes by SIMD packets as ((M_0 v_0 + M_1 v_1) + M_2 v_2) + ..., the others
/// as Eigen's coefficient sum (halves), then added to out. Why: Eigen's product is an inline
/// function that GCC may call out of line (its inline-unit-growth limit, reached in a large
/// translation unit), five calls per sample in the 3 x 3 LinearDo of bench_loop's MAGLEV loop
/// (docs/benchmarks.md); these loops are always inlined. Other types: Eigen's product.
template <bool Accumulate, class DO, class DM, class DV>
DOBC_ALWAYS_INLINE inline void small_product(Eigen::MatrixBase<DO>& out,
                                             const Eigen::MatrixBase<DM>& M,
                                             const Eigen::MatrixBase<DV>& v) noexcept {
  using Order = SmallProductOrder<DO, DM, DV>;
  constexpr int pr = Order::packet_rows();
  if constexpr (pr < 0) {
    if constexpr (Accumulate) out.noalias() += M * v;
    else out.noalias() = M * v;
  } else {
    using S = typename DM::Scalar;
    constexpr int C = Order::C;
    auto row = [&](int i) DOBC_ALWAYS_INLINE {
      S acc;
      if (i < pr) {  // a packet row: pmul, then pmadd (a * b + c) term by term
        acc = M.coeff(i, 0) * v.coeff(0);
        for_entries<C - 1>([&](int j) DOBC_ALWAYS_INLINE {
          acc = M.coeff(i, j + 1) * v.coeff(j + 1) + acc;
        });
      } else {
        auto term = [&](int j) DOBC_ALWAYS_INLINE { return S(M.coeff(i, j) * v.coeff(j)); };
        acc = halves_sum<0, C>(term);
      }
      if constexpr (Accumulate) out.coeffRef(i) = out.coeff(i) + acc;
      else out.coeffRef(i) = acc;
    };
    for_entries<Order::R>(row);
  }
}

}  // namespace detail
}  // namespace dobc
