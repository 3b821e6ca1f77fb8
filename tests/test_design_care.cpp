// CARE A'P + PA - PBR^-1B'P + Q = 0 (dobc/design/care.hpp): relative residual < 1e-9 and the
// solution against independent references on four systems, plus the input rejections.
//
// Reference P matrices: SciPy 1.10.1 / NumPy 1.24.2, scipy.linalg.solve_continuous_are(A, B, Q, R)
// (Debian python3-scipy; the script is scripts/design_reference.py),
// printed with 17 significant digits and copied here.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/QR>

#include "dobc/design/care.hpp"
#include "dobc/design/hurwitz.hpp"
#include "dobc/plants/maglev.hpp"
#include "support/check.hpp"

namespace {
using Eigen::MatrixXd;

void check_matrix_rel(const MatrixXd& got, const MatrixXd& ref, double rel) {
  CHECK(got.rows() == ref.rows() && got.cols() == ref.cols());
  const double scale = ref.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < ref.rows(); ++i)
    for (Eigen::Index j = 0; j < ref.cols(); ++j) CHECK_NEAR(got(i, j), ref(i, j), rel * scale);
}

void check_solution(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                    const MatrixXd& P) {
  CHECK(dobc::design::care_relative_residual(A, B, Q, R, P) < 1e-9);
  CHECK((P - P.transpose()).cwiseAbs().maxCoeff() == 0.0);  // returned exactly symmetric
  const MatrixXd K = R.ldlt().solve(B.transpose() * P);
  CHECK(dobc::design::is_hurwitz(MatrixXd(A - B * K)));
}
}  // namespace

int main() {
  namespace dd = dobc::design;

  // 1) double integrator, Q = I, R = 1: analytic P = [sqrt3 1; 1 sqrt3]
  //    (p12^2 = 1, 2 p12 = p22^2 - 1 ... gives p12 = 1, p22 = sqrt 3, p11 = p12 p22 = sqrt 3)
  {
    MatrixXd A(2, 2), B(2, 1);
    A << 0, 1, 0, 0;
    B << 0, 1;
    const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
    const MatrixXd P = dd::care(A, B, Q, R);
    CHECK_NEAR(P(0, 0), std::sqrt(3.0), 1e-12);
    CHECK_NEAR(P(0, 1), 1.0, 1e-12);
    CHECK_NEAR(P(1, 0), 1.0, 1e-12);
    CHECK_NEAR(P(1, 1), std::sqrt(3.0), 1e-12);
    check_solution(A, B, Q, R, P);
    CHECK(dd::care_residual(A, B, Q, R, P) < 1e-12);
    // residual helper is not trivially zero: a perturbed P has residual ~ the perturbation
    MatrixXd Pw = P;
    Pw(0, 0) += 1e-3;
    CHECK(dd::care_residual(A, B, Q, R, Pw) > 1e-4);
  }

  // 2) scalar: a P^2/r... x' = a x + b u: P = r (a + sqrt(a^2 + b^2 q / r)) / b^2
  {
    const double a = 2.0, b = 0.5, q = 3.0, r = 0.7;
    MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
    A << a;
    B << b;
    Q << q;
    R << r;
    const MatrixXd P = dd::care(A, B, Q, R);
    CHECK_REL(P(0, 0), r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b), 1e-13);
  }

  // 3) MAGLEV linear model (Chapter 12, FOUND parameters), Q = I3, R = 0.1
  {
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    const MatrixXd A = m.A, B = m.Bu, Q = MatrixXd::Identity(3, 3),
                   R = MatrixXd::Constant(1, 1, 0.1);
    const MatrixXd P = dd::care(A, B, Q, R);
    MatrixXd Pref(3, 3);  // SciPy solve_continuous_are
    Pref << 1.2721799183793735e+01, -1.2414719294989712e+02, -8.4128669182542490e+03,
        -1.2414719294989712e+02, 2.2976870085171736e+03, 6.1349595844208794e+04,
        -8.4128669182542490e+03, 6.1349595844208794e+04, 5.9785467716499660e+06;
    check_matrix_rel(P, Pref, 1e-9);
    CHECK_REL(P(0, 0), Pref(0, 0), 1e-8);
    check_solution(A, B, Q, R, P);
  }

  // 4) MAGLEV augmented with the integral of the air gap (LQR+I), Q = diag(1,1,1,1e9), R = 0.1:
  //    badly scaled (P spans 18 .. 1.7e8)
  {
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    MatrixXd A = MatrixXd::Zero(4, 4), B = MatrixXd::Zero(4, 1);
    A.topLeftCorner(3, 3) = m.A;
    A.bottomLeftCorner(1, 3) = m.C;
    B.topRows(3) = m.Bu;
    MatrixXd Q = MatrixXd::Identity(4, 4);
    Q(3, 3) = 1e9;
    const MatrixXd R = MatrixXd::Constant(1, 1, 0.1);
    const MatrixXd P = dd::care(A, B, Q, R);
    MatrixXd Pref(4, 4);  // SciPy solve_continuous_are
    Pref << 1.7967911628971294e+01, -2.2991837956783820e+02, -9.8571631083506145e+03,
        2.1000000000000473e+04, -2.2991837956783820e+02, 4.5420534344296575e+03,
        8.6045660198305748e+04, -4.8706158994629112e+05, -9.8571631083506145e+03,
        8.6045660198305748e+04, 6.5733608585944129e+06, -2.3848390682001938e+06,
        2.1000000000000473e+04, -4.8706158994629112e+05, -2.3848390682001938e+06,
        1.6768784020462015e+08;
    check_matrix_rel(P, Pref, 1e-8);
    CHECK_REL(P(0, 0), Pref(0, 0), 1e-6);
    check_solution(A, B, Q, R, P);
  }

  // 5) fixed "random" 4-state, 2-input system (numpy default_rng(12345) normals rounded to 3
  //    digits), open-loop unstable (eigenvalues -2.097, -0.867, 0.246, 2.840), non-diagonal R
  {
    MatrixXd A(4, 4), B(4, 2), R(2, 2);
    A << -1.424, 1.264, -0.871, -0.259, -0.075, -0.741, -1.368, 0.649, 0.361, -1.953, 2.347, 0.968,
        -0.759, 0.902, -0.467, -0.061;
    B << 0.789, -1.257, 0.576, 1.399, 1.322, -0.3, 0.903, -1.622;
    const MatrixXd Q = Eigen::Vector4d(1, 2, 3, 4).asDiagonal();
    R << 1.0, 0.2, 0.2, 2.0;
    const MatrixXd P = dd::care(A, B, Q, R);
    MatrixXd Pref(4, 4);  // SciPy solve_continuous_are
    Pref << 1.2613307274151935, -1.1002382833332847, 1.604118972943614, -1.7266066994691063,
        -1.1002382833332847, 3.7116297480113487, -4.642756459842188, 2.533518810255151,
        1.604118972943614, -4.642756459842188, 7.578340999609508, -3.3906983043610666,
        -1.7266066994691063, 2.533518810255151, -3.3906983043610666, 3.816722759480895;
    check_matrix_rel(P, Pref, 1e-11);
    check_solution(A, B, Q, R, P);
    MatrixXd Kref(2, 4);  // SciPy: R^-1 B' P
    Kref << 1.0239925470921494, -3.0265803282449566, 6.200741561307136, -1.0133781826012578,
        -0.5051021087533933, 2.232172516492804, -3.2627658993899855, 0.3719491243650909;
    check_matrix_rel(R.ldlt().solve(B.transpose() * P), Kref, 1e-11);
  }

  // 6) unstable 3-state system with complex unstable pair (1.865 +- 0.937i)
  {
    MatrixXd A(3, 3), B(3, 1);
    A << 1, 2, 0, 0, 0.5, 1, -1, 0, 2;
    B << 0, 0, 1;
    const MatrixXd Q = MatrixXd::Identity(3, 3), R = MatrixXd::Identity(1, 1);
    const MatrixXd P = dd::care(A, B, Q, R);
    MatrixXd Pref(3, 3);  // SciPy solve_continuous_are
    Pref << 25.315002992748393, 38.62069780274781, 6.254654091374533, 38.62069780274781,
        68.44844232004515, 14.964332044265726, 6.254654091374533, 14.964332044265726,
        7.910047723033338;
    check_matrix_rel(P, Pref, 1e-11);
    check_solution(A, B, Q, R, P);
  }

  // 7) Q = 0 with a stable A: P = 0 (the stabilising solution is the zero matrix)
  {
    MatrixXd A(2, 2), B(2, 1);
    A << -1, 1, 0, -2;
    B << 0, 1;
    const MatrixXd P = dd::care(A, B, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1));
    CHECK(P.cwiseAbs().maxCoeff() < 1e-13);
  }


  // 8) 8 states, 3 inputs, fixed random (numpy default_rng(2026) normals rounded to 2 digits),
  //    4 unstable eigenvalues incl. two complex pairs; SciPy reference (diagonal, two
  //    off-diagonal entries and one gain row)
  {
    MatrixXd A(8, 8), B(8, 3);
    A << -0.79, 0.24, -1.9, 1.4, 0.64, -0.29, -0.31, 0.3, -0.27, -0.23, 0.72, 0.51, -0.06, -0.09,
        0.16, -0.61, -0.4, 0.55, -0.13, -1.37, -0.48, 0.66, -0.23, -0.15, 0.64, 1.82, -0.71, 1.35,
        -1.23, 0.17, -1.17, 1.35, 0.83, 1.14, -0.89, 0.68, -0.52, -0.46, 0.51, 0.88, 0.2, -0.63,
        -0.83, 1.44, 0.59, 0.72, 2.18, -0.82, 2.56, 3.15, 1.62, 0.83, -0.66, 0.99, -0.44, -0.02,
        -0.29, 0.28, 1.29, -0.56, -0.99, -1., -0.97, -1.43;
    B << -0.91, 1.29, -0.59, 0.26, -1.22, 0.17, -1.74, -0.7, 2.25, -0.58, 1.12, 0.46, -0.15, -0.65,
        1.29, -0.18, 1.53, -0.72, 0.06, 0.47, 0.37, -1.23, -0.66, -0.2;
    const MatrixXd Q = MatrixXd::Identity(8, 8);
    const MatrixXd R = Eigen::Vector3d(1.0, 0.5, 2.0).asDiagonal();
    const MatrixXd P = dd::care(A, B, Q, R);
    Eigen::VectorXd dref(8);  // SciPy diag(P)
    dref << 16.915664137482064, 20.790747762421233, 5.635350102653664, 19.371898231064087,
        9.436733497950433, 5.259319160789885, 7.5945322904477255, 1.9875592621925546;
    for (int i = 0; i < 8; ++i) CHECK_REL(P(i, i), dref(i), 1e-10);
    CHECK_REL(P(0, 7), 2.8403893843350616, 1e-10);
    CHECK_REL(P(3, 5), -5.621482613269097, 1e-10);
    const MatrixXd K = R.ldlt().solve(B.transpose() * P);
    Eigen::VectorXd k2(8);  // SciPy row 3 of R^-1 B' P
    k2 << -1.5770962589564885, -3.0583599457535255, 2.344943739326979, -3.7814799622065007,
        -0.01128734276207306, 2.078445522850208, 1.7542533415288033, -1.3878429357527742;
    for (int j = 0; j < 8; ++j) CHECK_NEAR(K(2, j), k2(j), 1e-10 * 4.0);
    check_solution(A, B, Q, R, P);
  }

  // 9) lightly damped oscillator with tiny weights: the Hamiltonian eigenvalues are
  //    +-8.66e-4 +- 1i, close to the imaginary axis. SciPy:
  //    P = [7.320516014335490e-04 4.999998750143870e-07; 4.999998750143870e-07 7.320507354083969e-04]
  {
    MatrixXd A(2, 2), B(2, 1);
    A << 0, 1, -1, -1e-3;
    B << 0, 1;
    const MatrixXd Q = 1e-6 * MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
    const MatrixXd P = dd::care(A, B, Q, R);
    CHECK_REL(P(0, 0), 7.320516014335490e-04, 1e-9);
    CHECK_REL(P(0, 1), 4.999998750143870e-07, 1e-7);
    CHECK_REL(P(1, 1), 7.320507354083969e-04, 1e-9);
    check_solution(A, B, Q, R, P);
  }

  // 10) the Schur step alone (no Newton refinement) is already accurate; refinement does not
  //     make it worse (MAGLEV + integral, the worst scaled case above)
  {
    const auto m = dobc::plants::linear_model(dobc::plants::MaglevParams{});
    MatrixXd A = MatrixXd::Zero(4, 4), B = MatrixXd::Zero(4, 1);
    A.topLeftCorner(3, 3) = m.A;
    A.bottomLeftCorner(1, 3) = m.C;
    B.topRows(3) = m.Bu;
    MatrixXd Q = MatrixXd::Identity(4, 4);
    Q(3, 3) = 1e9;
    const MatrixXd R = MatrixXd::Constant(1, 1, 0.1);
    const double r0 = dd::care_relative_residual(A, B, Q, R, dd::care(A, B, Q, R, 0));
    const double r4 = dd::care_relative_residual(A, B, Q, R, dd::care(A, B, Q, R, 4));
    CHECK(r0 < 1e-8);  // 5.4e-10 observed (GCC 12, Eigen 3.4)
    CHECK(r4 <= r0);
    CHECK(r4 < 1e-13);  // 1.2e-16 observed
  }

  // Rejections, each naming the parameter
  {
    MatrixXd A(2, 2), B(2, 1);
    A << 0, 1, 0, 0;
    B << 0, 1;
    const MatrixXd I2 = MatrixXd::Identity(2, 2), R1 = MatrixXd::Identity(1, 1);
    CHECK_THROWS_NAMING(dd::care(MatrixXd::Zero(2, 3), B, I2, R1), "A");
    CHECK_THROWS_NAMING(dd::care(A, MatrixXd::Zero(3, 1), I2, R1), "B");
    CHECK_THROWS_NAMING(dd::care(A, B, MatrixXd::Identity(3, 3), R1), "Q");
    MatrixXd Qns = I2;
    Qns(0, 1) = 0.5;  // not symmetric
    CHECK_THROWS_NAMING(dd::care(A, B, Qns, R1), "Q: must be symmetric");
    // an indefinite Q is no longer refused as such (CAREX 3, 4, tests/test_design_scipy_care).
    // Q = diag(-1, 1): the Hamiltonian polynomial s^4 - s^2 - 1 has roots +-1.272 and +-0.786i
    // (on the axis): no stabilising solution, refused with that cause
    MatrixXd Qneg = I2;
    Qneg(0, 0) = -1.0;
    CHECK_THROWS_NAMING(dd::care(A, B, Qneg, R1), "(A, B, Q, R): no stabilising solution");
    // Q = diag(1, -1): Hamiltonian s^4 + s^2 + 1, roots +-0.5 +- 0.866i: solved, and verified by
    // the residual and the closed loop
    MatrixXd Qind = I2;
    Qind(1, 1) = -1.0;
    const MatrixXd Pind = dd::care(A, B, Qind, R1);
    CHECK(dd::care_relative_residual(A, B, Qind, R1, Pind) < 1e-14);
    CHECK(dd::is_hurwitz(MatrixXd(A - B * B.transpose() * Pind)));
    CHECK_THROWS_NAMING(dd::care(A, B, I2, MatrixXd::Zero(1, 1)), "R: must be positive definite");
    CHECK_THROWS_NAMING(dd::care(A, B, I2, MatrixXd::Identity(2, 2)), "R");
    MatrixXd Anan = A;
    Anan(0, 0) = std::nan("");
    CHECK_THROWS_NAMING(dd::care(Anan, B, I2, R1), "A");
    // not stabilisable: unstable mode at +1 uncontrollable
    MatrixXd Au(2, 2), Bu(2, 1);
    Au << 1, 0, 0, -1;
    Bu << 0, 1;
    CHECK_THROWS_NAMING(dd::care(Au, Bu, I2, R1), "(A, B): not stabilisable");
    // undetectable mode on the imaginary axis: A = 0 (1 state) with Q = 0 -> Hamiltonian
    // eigenvalues at 0
    CHECK_THROWS_NAMING(dd::care(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1),
                                 MatrixXd::Ones(1, 1)),
                        "(Q, A)");
    // oscillator with Q = 0: unobservable modes at +-i
    MatrixXd Ao(2, 2);
    Ao << 0, 1, -1, 0;
    CHECK_THROWS_NAMING(dd::care(Ao, B, MatrixXd::Zero(2, 2), R1), "(Q, A)");
    CHECK_THROWS_NAMING(dd::care(A, B, I2, R1, -1), "refinement_steps");
    // the same defects hidden by an orthogonal change of coordinates T (so that nothing is
    // exactly block triangular and a defective imaginary pair splits by ~sqrt(eps)):
    MatrixXd M(4, 4);
    M << 0.3, -1.2, 0.5, 2.0, 1.1, 0.4, -0.7, 0.2, -0.6, 0.9, 1.3, -0.4, 0.8, 0.1, 0.2, 1.5;
    const MatrixXd T = Eigen::HouseholderQR<MatrixXd>(M).householderQ();
    //  (a) a second oscillator at +-3i unobserved by Q (first block damped and observed)
    MatrixXd A4 = MatrixXd::Zero(4, 4), B4(4, 1), Q4 = MatrixXd::Zero(4, 4);
    A4(0, 0) = -0.5;
    A4(0, 1) = 1;
    A4(1, 0) = -4;
    A4(2, 3) = 1;
    A4(3, 2) = -9;
    B4 << 0, 1, 0, 1;
    Q4(0, 0) = Q4(1, 1) = 1;
    const MatrixXd R1b = MatrixXd::Identity(1, 1);
    CHECK_THROWS_NAMING(dd::care(MatrixXd(T * A4 * T.transpose()), MatrixXd(T * B4),
                                 MatrixXd(T * Q4 * T.transpose()), R1b),
                        "(Q, A)");
    //  (b) a defective (Jordan) pair at +-i, unobserved
    MatrixXd Aj = MatrixXd::Zero(4, 4), Bj(4, 1), Qj = MatrixXd::Zero(4, 4);
    Aj(0, 1) = 1;
    Aj(1, 0) = -1;
    Aj(2, 3) = 1;
    Aj(3, 2) = -1;
    Aj(0, 2) = 1;
    Bj << 0, 0, 0, 1;
    Qj(2, 2) = Qj(3, 3) = 1;
    CHECK_THROWS_NAMING(dd::care(MatrixXd(T * Aj * T.transpose()), MatrixXd(T * Bj),
                                 MatrixXd(T * Qj * T.transpose()), R1b),
                        "(Q, A)");
    //  (c) the same plant as (b) but with Q = I is fine (detectable) and accurate
    const MatrixXd Ar = T * Aj * T.transpose(), Br = T * Bj;
    const MatrixXd Pr = dd::care(Ar, Br, MatrixXd::Identity(4, 4), R1b);
    check_solution(Ar, Br, MatrixXd::Identity(4, 4), R1b, Pr);
  }
  return dobc_test::report("test_design_care");
}
