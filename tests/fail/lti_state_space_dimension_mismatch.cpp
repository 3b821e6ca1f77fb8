// Must NOT compile: converting a 3-state model into a 2-state StateSpace (static_assert in
// dobc::lti::StateSpace's converting constructor).
// EXPECT-ERROR: state dimensions differ
#include "dobc/lti/state_space.hpp"

int main() {
  const dobc::lti::StateSpace<3, 1, 1> s3;
  const dobc::lti::StateSpace<2, 1, 1> s2(s3);
  (void)s2;
  return 0;
}
