// Pole placement (dobc/design/place.hpp): Ackermann (single input) hits the requested poles
// (real and complex) and matches a hand-derived gain; the multi-input Sylvester method hits
// them too; controllability matrix / condition number; rejections naming the parameter.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "dobc/design/ackermann.hpp"
#include "dobc/design/geso.hpp"
#include "dobc/design/hurwitz.hpp"
#include "dobc/design/place.hpp"
#include "dobc/plants/maglev.hpp"
#include "support/check.hpp"

namespace {
using Eigen::MatrixXd;
// max over requested poles of the distance to the nearest closed-loop eigenvalue
double pole_error(const MatrixXd& Acl, const Eigen::VectorXcd& want) {
  Eigen::EigenSolver<MatrixXd> es(Acl, false);
  const Eigen::VectorXcd got = es.eigenvalues();
  std::vector<bool> used(static_cast<std::size_t>(got.size()), false);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < want.size(); ++i) {
    double best = 1e300;
    Eigen::Index bj = 0;
    for (Eigen::Index j = 0; j < got.size(); ++j)
      if (!used[static_cast<std::size_t>(j)] && std::abs(got(j) - want(i)) < best) {
        best = std::abs(got(j) - want(i));
        bj = j;
      }
    used[static_cast<std::size_t>(bj)] = true;
    worst = std::max(worst, best / std::max(1.0, std::abs(want(i))));
  }
  return worst;
}
}  // namespace

int main() {
  // design::ackermann / ackermann_observer (ackermann.hpp, product form): closed forms and
  // clustered roots. Double integrator, poles -1, -2: s^2 + 3 s + 2, so k = [2 3] (u = -k x)
  // and the dual l = [3; 2] for c = [1 0].
  {
    const MatrixXd A = (MatrixXd(2, 2) << 0, 1, 0, 0).finished();
    const Eigen::VectorXcd r = (Eigen::VectorXcd(2) << -1.0, -2.0).finished();
    const Eigen::RowVectorXd k = dobc::design::ackermann(A, Eigen::Vector2d(0, 1), r);
    CHECK_NEAR(k(0), 2.0, 1e-14);
    CHECK_NEAR(k(1), 3.0, 1e-14);
    const Eigen::VectorXd l = dobc::design::ackermann_observer(A, Eigen::RowVector2d(1, 0), r);
    CHECK_NEAR(l(0), 3.0, 1e-14);
    CHECK_NEAR(l(1), 2.0, 1e-14);
    // complex pair -1 +- 2i: s^2 + 2 s + 5 -> k = [5 2]
    const Eigen::VectorXcd rc = (Eigen::VectorXcd(2) << std::complex<double>(-1, 2),
                                 std::complex<double>(-1, -2)).finished();
    const Eigen::RowVectorXd kc = dobc::design::ackermann(A, Eigen::Vector2d(0, 1), rc);
    CHECK_NEAR(kc(0), 5.0, 1e-14);
    CHECK_NEAR(kc(1), 2.0, 1e-14);
    // five poles clustered at z = 0.999 on the scaled chain (the sampled ESO's case): the
    // product form keeps det(zI - (A - l c)) = (z - 0.999)^5 to 1e-10 relative at z = 2, -1
    MatrixXd M = MatrixXd::Zero(5, 5);
    for (int a = 0; a < 5; ++a) {
      double f = 1.0;
      for (int b = a; b < 5; ++b) {
        if (b > a) f /= (b - a);
        M(a, b) = f;
      }
    }
    Eigen::RowVectorXd c = Eigen::RowVectorXd::Zero(5);
    c(0) = 1.0;
    const Eigen::VectorXd lz = dobc::design::ackermann_observer(M, c, Eigen::VectorXcd::Constant(5, 0.999));
    const MatrixXd E = M - lz * c;
    for (double z : {2.0, -1.0}) {
      const double got = (z * MatrixXd::Identity(5, 5) - E).determinant();
      const double want = std::pow(z - 0.999, 5);
      CHECK(std::abs(got - want) <= 1e-10 * std::abs(want));
    }
    CHECK_THROWS_NAMING(dobc::design::ackermann(MatrixXd::Identity(2, 2), Eigen::Vector2d(1, 1), r), "(A, b)");
    CHECK_THROWS_NAMING(dobc::design::ackermann_observer(MatrixXd::Identity(2, 2), Eigen::RowVector2d(1, 1), r),
                        "(A, c)");
    CHECK_THROWS_NAMING(dobc::design::ackermann(A, Eigen::Vector3d(0, 1, 0), r), "b");
    CHECK_THROWS_NAMING(dobc::design::ackermann(A, Eigen::Vector2d(0, 1), Eigen::VectorXcd::Constant(3, -1.0)),
                        "roots");
  }
  namespace dd = dobc::design;
  using C = std::complex<double>;

  // double integrator, poles -2, -3: det(sI - A + bK) = s^2 + k2 s + k1 -> K = [6, 5]
  {
    MatrixXd A(2, 2), b(2, 1);
    A << 0, 1, 0, 0;
    b << 0, 1;
    const MatrixXd K = dd::place(A, b, Eigen::Vector2d(-2, -3));  // any real Eigen vector
    CHECK_NEAR(K(0, 0), 6.0, 1e-12);
    CHECK_NEAR(K(0, 1), 5.0, 1e-12);
    const MatrixXd W = dd::controllability_matrix(A, b);  // [b Ab] = [0 1; 1 0]
    CHECK(W(0, 0) == 0.0 && W(1, 0) == 1.0 && W(0, 1) == 1.0 && W(1, 1) == 0.0);
    CHECK_NEAR(dd::controllability_condition(A, b), 1.0, 1e-14);
  }
  // MAGLEV (3 states, unstable open loop): place the LQR poles of (12.31) and recover the LQR
  // gain (single input: the gain is unique). Poles from SciPy/NumPy (test_design_lqr):
  // -19.301573882128956, -7.1539740382935175 +- 16.949005300050402 i;
  // K = [60.579996113303494, -591.1771092852243, -40061.27103930594] (u = -K x)
  {
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    Eigen::VectorXcd p(3);
    p << C(-19.301573882128956, 0), C(-7.1539740382935175, 16.949005300050402),
        C(-7.1539740382935175, -16.949005300050402);
    const MatrixXd K = dd::place(m.A, m.Bu, p);
    CHECK(pole_error(MatrixXd(m.A - m.Bu * K), p) < 1e-9);
    CHECK_REL(K(0, 0), 60.579996113303494, 1e-8);
    CHECK_REL(K(0, 1), -591.1771092852243, 1e-8);
    CHECK_REL(K(0, 2), -40061.27103930594, 1e-8);
    // book convention u = Kx x: place returns u = -K x, so Kx = -K
    const MatrixXd Kx = -K;
    CHECK(pole_error(MatrixXd(m.A + m.Bu * Kx), p) < 1e-9);
  }
  // 4-state chain with a triple-and-one pole set, including complex pair
  {
    MatrixXd A(4, 4), b(4, 1);
    A << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 2, -1, 3, 0.5;
    b << 0, 0, 0, 1;
    Eigen::VectorXcd p(4);
    p << C(-1, 1), C(-1, -1), C(-4, 0), C(-5, 0);
    const MatrixXd K = dd::place(A, b, p);
    CHECK(pole_error(MatrixXd(A - b * K), p) < 1e-10);
    // char poly (s^2+2s+2)(s+4)(s+5) = s^4 + 11 s^3 + 40 s^2 + 58 s + 40
    const Eigen::VectorXd cp = dd::characteristic_polynomial(MatrixXd(A - b * K));
    CHECK_NEAR(cp(1), 11.0, 1e-10);
    CHECK_NEAR(cp(2), 40.0, 1e-10);
    CHECK_NEAR(cp(3), 58.0, 1e-10);
    CHECK_NEAR(cp(4), 40.0, 1e-10);
  }
  // multi-input (KNV robust eigenstructure assignment): 4 states, 2 inputs, the fixed random system of
  // test_design_care; real and complex requested poles, and a pole of multiplicity 2 = m
  {
    MatrixXd A(4, 4), B(4, 2);
    A << -1.424, 1.264, -0.871, -0.259, -0.075, -0.741, -1.368, 0.649, 0.361, -1.953, 2.347, 0.968,
        -0.759, 0.902, -0.467, -0.061;
    B << 0.789, -1.257, 0.576, 1.399, 1.322, -0.3, 0.903, -1.622;
    Eigen::VectorXcd p(4);
    p << C(-1, 0), C(-2, 0), C(-3, 0.5), C(-3, -0.5);
    const MatrixXd K = dd::place(A, B, p);
    CHECK(K.rows() == 2 && K.cols() == 4);
    CHECK(pole_error(MatrixXd(A - B * K), p) < 1e-9);
    Eigen::VectorXcd p2(4);
    p2 << C(-2, 0), C(-2, 0), C(-5, 0), C(-6, 0);
    const MatrixXd K2 = dd::place(A, B, p2);
    const Eigen::VectorXd cp = dd::characteristic_polynomial(MatrixXd(A - B * K2));
    const Eigen::VectorXd want = dobc::poly_from_roots(p2);
    for (int k = 1; k <= 4; ++k) CHECK_NEAR(cp(k), want(k), 1e-8 * std::abs(want(k)));
  }
  // observer gain by duality: ESO of a double integrator with bandwidth poles at -10:
  // A = [0 1 0; 0 0 1; 0 0 0], C = [1 0 0] -> L = (30, 300, 1000) (coefficients of (s+10)^3)
  {
    MatrixXd A = MatrixXd::Zero(3, 3), Cm(1, 3);
    A(0, 1) = 1.0;
    A(1, 2) = 1.0;
    Cm << 1, 0, 0;
    const MatrixXd L = dd::place_observer(A, Cm, Eigen::VectorXd(Eigen::Vector3d(-10, -10, -10)));
    CHECK(L.rows() == 3 && L.cols() == 1);
    CHECK_NEAR(L(0, 0), 30.0, 1e-9);
    CHECK_NEAR(L(1, 0), 300.0, 1e-8);
    CHECK_NEAR(L(2, 0), 1000.0, 1e-7);
    // unobservable: C sees only the last state of the chain
    MatrixXd Cb(1, 3);
    Cb << 0, 0, 1;
    CHECK_THROWS_NAMING(dd::place_observer(A, Cb, Eigen::VectorXd(Eigen::Vector3d(-1, -2, -3))),
                        "(A, C): not observable");
    CHECK_THROWS_NAMING(dd::place_observer(A, MatrixXd::Ones(1, 2),
                                           Eigen::VectorXd(Eigen::Vector3d(-1, -2, -3))),
                        "C");
  }
  // rejections
  {
    MatrixXd A(2, 2), b(2, 1);
    A << 1, 0, 0, 2;
    b << 1, 0;  // second mode uncontrollable
    CHECK(std::isinf(dd::controllability_condition(A, b)) || dd::controllability_condition(A, b) > 1e15);
    CHECK_THROWS_NAMING(dd::place(A, b, Eigen::VectorXd(Eigen::Vector2d(-1, -2))), "(A, B)");
    CHECK_THROWS_NAMING(dd::place(A, b, Eigen::VectorXd(Eigen::Vector2d(-1, -2))),
                        "(A, B): not controllable: the mode at s = 2 + 0i is uncontrollable (PBH margin");
    MatrixXd bb(2, 1);
    bb << 1, 1;
    CHECK_THROWS_NAMING(dd::place(A, bb, Eigen::VectorXd(Eigen::Vector3d(-1, -2, -3))), "poles");
    Eigen::VectorXcd unpaired(2);
    unpaired << C(-1, 1), C(-2, 0);
    CHECK_THROWS_NAMING(dd::place(A, bb, unpaired), "roots");
    CHECK_THROWS_NAMING(dd::place(A, MatrixXd::Ones(3, 1), Eigen::VectorXd(Eigen::Vector2d(-1, -2))),
                        "B");
    CHECK_THROWS_NAMING(dd::place(MatrixXd::Ones(2, 3), bb, Eigen::VectorXd(Eigen::Vector2d(-1, -2))),
                        "A");
  }
  // the multi-output GESO gain of Chapter 6 (design::geso_gain with r = 2 outputs, q = 2
  // disturbances: the robust placement on the extended pair (Abar, Cbar) of (6.7))
  {
    MatrixXd A(3, 3), Bd(3, 2), Cm(2, 3);
    A << 0, 1, 0, -1, -2, 1, 0, 0, -3;
    Bd << 1, 0, 0, 0, 0, 1;
    Cm << 1, 0, 0, 0, 0, 1;
    Eigen::VectorXd poles(5);
    poles << -4, -5, -6, -7, -8;
    const MatrixXd L = dd::geso_gain(A, Bd, Cm, poles);
    CHECK(L.rows() == 5 && L.cols() == 2);
    const auto m = dd::extended_model(A, MatrixXd::Zero(3, 1), Bd, Cm);
    Eigen::VectorXd ev = Eigen::EigenSolver<MatrixXd>(MatrixXd(m.A - L * m.C), false).eigenvalues().real();
    std::sort(ev.data(), ev.data() + ev.size());
    for (int i = 0; i < 5; ++i) CHECK_NEAR(ev(i), -8.0 + i, 1e-8);
    // a disturbance that y cannot see: d2 on a state no output measures
    MatrixXd Cu(2, 3);
    Cu << 1, 0, 0, 0, 1, 0;
    MatrixXd Ad = MatrixXd::Zero(3, 3);
    Ad(0, 0) = -1;
    Ad(1, 1) = -2;
    Ad(2, 2) = -3;
    CHECK_THROWS_NAMING(dd::geso_gain(Ad, Bd, Cu, poles), "(Abar, Cbar)");
  }
  return dobc_test::report("test_design_place");
}
