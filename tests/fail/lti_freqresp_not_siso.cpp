// Must NOT compile: freqresp() of a fixed-size two-input model (static_assert: SISO only; the
// MIMO response is lti::evaluate()).
// EXPECT-ERROR: needs a SISO StateSpace
#include "dobc/lti/frequency_response.hpp"

int main() {
  const dobc::lti::StateSpace<2, 2, 1> s;
  const auto g = dobc::lti::freqresp(s, 1.0);
  (void)g;
  return 0;
}
