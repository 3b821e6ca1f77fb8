#pragma once
// Shared helpers of the observer tests: the observer concept (docs/design.md) checked the same
// way for every observer.
#include <utility>

namespace dobc_test {

/// The state an observer starts from after initialize(y0) (d̂ = 0 at the first measurement),
/// e.g. to stack it beside the plant state in a hand-written continuous loop.
template <class Obs, class Y>
typename Obs::State initial_state(const Obs& obs, const Y& y0) {
  Obs o = obs;
  o.initialize(y0);
  return o.state();
}

}  // namespace dobc_test
