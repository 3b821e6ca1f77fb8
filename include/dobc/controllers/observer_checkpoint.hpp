#pragma once
/// @file
/// The checkpoint a composite controller keeps of the observer it owns (run-time contract,
/// docs/design.md): detail::Checkpoint<Observer> wherever the observer can be rolled back (it
/// has Snapshot / save / restore, or it is copy-assignable); otherwise none. An observer built
/// from C++17 lambdas without Snapshot is not copy-assignable (a closure's copy assignment is
/// deleted before C++20): the composite still rejects a sample whose command is not finite,
/// but cannot restore that observer's step (`exact` is false). An observer with Snapshot
/// (contract item 3) or a copy-assignable one is restored exactly.
#include <type_traits>

#include "dobc/controllers/controller.hpp"

namespace dobc::detail {

/// Whether T's run-time state can be saved and restored.
template <class T>
inline constexpr bool can_checkpoint_v = has_snapshot<T>::value || std::is_copy_assignable_v<T>;

/// detail::Checkpoint<T> where T can be rolled back (file comment).
template <class T, bool = can_checkpoint_v<T>>
class ObserverCheckpoint : public Checkpoint<T> {
 public:
  /// true: restore() gives back the saved state exactly
  static constexpr bool exact = true;
  /// @param obj the observer whose state is saved (sizes taken from it; may allocate)
  explicit ObserverCheckpoint(const T& obj) : Checkpoint<T>(obj) {}
};
/// No rollback for a T that has no Snapshot and cannot be assigned (file comment).
template <class T>
class ObserverCheckpoint<T, false> {
 public:
  /// false: restore() does nothing
  static constexpr bool exact = false;
  /// @param obj not used
  explicit ObserverCheckpoint(const T& obj) { (void)obj; }
  /// Does nothing; never throws.
  void save(const T&) noexcept {}
  /// Does nothing; never throws.
  void restore(T&) const noexcept {}
};

}  // namespace dobc::detail
