// Must NOT compile: an ESO of plant order 0 (static_assert).
// EXPECT-ERROR: the plant order N must be >= 1
#include "dobc/observers/linear_eso.hpp"

int main() {
  dobc::LinearEso<0> eso(Eigen::VectorXd::Ones(1), 1.0, 0.01);
  (void)eso;
  return 0;
}
