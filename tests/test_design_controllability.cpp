// Scale-invariant PBH tests (dobc/design/controllability.hpp): the one controllability /
// stabilisability / observability / detectability implementation shared by care, place and
// place_observer.
#include <cmath>
#include <complex>
#include <cstdio>

#include <Eigen/Core>
#include <Eigen/QR>

#include "dobc/design/controllability.hpp"
#include "dobc/design/place.hpp"
#include "support/check.hpp"
#include "support/scipy_cases.hpp"

int main() {
  namespace dd = dobc::design;
  using Eigen::MatrixXd;
  MatrixXd M(4, 4);
  M << 0.3, -1.2, 0.5, 2.0, 1.1, 0.4, -0.7, 0.2, -0.6, 0.9, 1.3, -0.4, 0.8, 0.1, 0.2, 1.5;
  const MatrixXd T = Eigen::HouseholderQR<MatrixXd>(M).householderQ();

  // 1) invariance: a common time scale (A, B) -> (c A, c B) and input units B -> B S leave the
  //    margin unchanged
  {
    MatrixXd A(3, 3), B(3, 2);
    A << 0, 1, 0, 0, 0, 1, -2, -3, -4;
    B << 0, 1, 1, 0, 0, 1;
    const dd::PbhMode w = dd::controllability_margin(A, B);
    CHECK(w.tested);
    CHECK(w.margin > 1e-3);
    MatrixXd S(2, 2);
    S << 1e3, 0, 0, 1e3;  // same input unit change for both inputs
    const dd::PbhMode w2 = dd::controllability_margin(MatrixXd(1e6 * A), MatrixXd(1e6 * B * S));
    CHECK_REL(w2.margin, w.margin, 1e-9);
    CHECK(dd::is_controllable(A, B));
  }
  // 2) an uncontrollable unstable mode: named with the mode and the margin
  {
    MatrixXd A(2, 2), b(2, 1);
    A << 1, 0, 0, 2;
    b << 1, 0;
    const dd::PbhMode w = dd::controllability_margin(A, b);
    CHECK(w.margin <= dd::pbh_tolerance);
    CHECK_NEAR(w.mode.real(), 2.0, 1e-12);
    CHECK(!dd::is_controllable(A, b));
    CHECK(!dd::is_stabilisable(A, b));
    CHECK_THROWS_NAMING(dd::place(A, b, Eigen::Vector2d(-1, -2)),
                        "(A, B): not controllable: the mode at s = 2 + 0i is uncontrollable");
    CHECK_THROWS_NAMING(dd::place(A, b, Eigen::Vector2d(-1, -2)), "PBH margin");
  }
  // 3) an uncontrollable STABLE mode: stabilisable, not controllable
  {
    MatrixXd A(2, 2), b(2, 1);
    A << -1, 0, 0, 2;
    b << 0, 1;
    CHECK(!dd::is_controllable(A, b));
    CHECK(dd::is_stabilisable(A, b));
    CHECK(dd::detectability_margin(A, MatrixXd(b.transpose())).margin > 0.1);
    CHECK(!dd::is_observable(A, MatrixXd(b.transpose())));
  }
  // 4) a Hurwitz A of huge norm (as CAREX 20, |A|_F = 6e11): no mode enters the
  //    stabilisability test, whatever B
  {
    MatrixXd A(2, 2), b(2, 1);
    A << -0.016, 6e11, 0, -1;
    b << 0, 0;
    const dd::PbhMode w = dd::stabilisability_margin(A, b);
    CHECK(!w.tested);
    CHECK(std::isinf(w.margin));
    CHECK(dd::is_stabilisable(A, b));
  }
  // 5) a defective (Jordan) unstable pair hidden by an orthogonal change of coordinates,
  //    uncontrollable: the computed eigenvalues split by ~sqrt(eps), the cluster mean finds it
  {
    MatrixXd A = MatrixXd::Zero(4, 4), b = MatrixXd::Zero(4, 1);
    A(0, 0) = A(1, 1) = 1.0;
    A(0, 1) = 1.0;
    A(2, 2) = -1.0;
    A(3, 3) = -2.0;
    A(2, 3) = 1.0;
    b(3, 0) = 1.0;
    const MatrixXd At = T * A * T.transpose(), bt = T * b;
    const dd::PbhMode w = dd::stabilisability_margin(At, bt);
    CHECK(w.margin <= dd::pbh_tolerance);
    CHECK_NEAR(w.mode.real(), 1.0, 1e-6);
    CHECK_THROWS_NAMING(dd::place_observer(MatrixXd(At.transpose()), MatrixXd(bt.transpose()),
                                           Eigen::Vector4d(-1, -2, -3, -4)),
                        "(A, C): not observable: the mode at s = 1");
  }
  // 6) SciPy's 10x10 system with 9 inputs: the controllability matrix has condition ~1e37
  //    (it grows like |A|^(n-1)) although the system is comfortably controllable
  {
    for (const auto& c : dobc_test::read_scipy_cases("design_place.txt")) {
      if (c.name != "big_10x9_real" && c.name != "big_11x10") continue;
      const dd::PbhMode w = dd::controllability_margin(c.mat.at("A"), c.mat.at("B"));
      const double kappa = dd::controllability_condition(c.mat.at("A"), c.mat.at("B"));
      std::printf("%s: PBH margin %.3g at s = %.6g%+.6gi, condition of [B AB ...] %.3g\n",
                  c.name.c_str(), w.margin, w.mode.real(), w.mode.imag(), kappa);
      CHECK(w.margin > 1e-6);
      CHECK(kappa > 1e30);
    }
  }
  return dobc_test::report("test_design_controllability");
}
