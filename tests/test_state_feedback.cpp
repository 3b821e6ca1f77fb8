// State feedback (controllers/state_feedback.hpp): the output-reference feedforward gain N
// (issue 27 item 19) against closed forms and in closed loop (zero steady-state offset), and
// the run-time contract of StateFeedback / StateFeedbackOutputReference / StateFeedbackIntegral
// (items 3, 10, 18): run-time sizes checked (rejected_size), a rejected sample changes
// nothing, Snapshot / save / restore, messages with the sizes expected and got.
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>

#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using Ss = dobc::StepStatus;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// m x'' + c x' + k x = u + d, the full state measured
struct MassSpringDamper {
  static constexpr int nx = 2, nu = 1, nd = 1, ny = 2;
  using State = Eigen::Vector2d;
  using Input = Eigen::Matrix<double, 1, 1>;
  using Disturbance = Eigen::Matrix<double, 1, 1>;
  using Output = Eigen::Vector2d;
  double m = 2.0, c = 0.5, k = 3.0;
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    return State(x(1), (-k * x(0) - c * x(1) + u(0) + d(0)) / m);
  }
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }
};

std::string message_of(const std::function<void()>& f) {
  std::string m;
  dobc_test::throws_naming(f, "", &m);
  return m;
}
}  // namespace

int main() {
  // ---- the feedforward gain N: closed forms ---------------------------------------------------
  {
    // mass-spring-damper, u = K x: A + B K = [0 1; -(k + k1)/m, -(c + k2)/m], DC gain from u to
    // x1 = (1/m) / ((k + k1)/m) = 1/(k + k1): N = k + k1 = 8
    const double m = 2.0, c = 0.5, k = 3.0;
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -k / m, -c / m;
    const V2 B(0.0, 1.0 / m);
    const Eigen::RowVector2d C(1.0, 0.0), K(-5.0, -7.5);
    const Eigen::MatrixXd N = dobc::output_reference_gain(A, B, C, K);
    CHECK(N.rows() == 1 && N.cols() == 1);
    CHECK_NEAR(N(0, 0), 8.0, 1e-13);
    const auto sf = dobc::state_feedback_output_reference(A, B, C, K);
    CHECK_NEAR(sf.feedforward_gain()(0, 0), 8.0, 1e-13);
    CHECK(sf.gain() == K);
    // u = K x + N r
    auto sf2 = sf;
    CHECK_NEAR(sf2.update(0.0, 0.0, V2(0.5, -1.0), V1(2.0), V1::Zero())(0),
               -5.0 * 0.5 + 7.5 + 8.0 * 2.0, 1e-12);
    CHECK(sf2.status() == Ss::ok);

    // double integrator, K = [-k1 -k2]: N = k1
    Eigen::Matrix2d Ai;
    Ai << 0.0, 1.0, 0.0, 0.0;
    CHECK_NEAR(dobc::output_reference_gain(Ai, V2(0, 1), C, Eigen::RowVector2d(-4.0, -4.0))(0, 0),
               4.0, 1e-13);

    // discrete: x+ = 0.9 x + 0.1 u, K = -2: 0.9 + 0.1 K = 0.7, DC gain 0.1 / (1 - 0.7) = 1/3
    CHECK_NEAR(dobc::output_reference_gain(V1(0.9), V1(0.1), V1(1.0), V1(-2.0),
                                           dobc::PlantTime::discrete)(0, 0),
               3.0, 1e-13);
    // the same numbers read as a continuous plant: -(0.9 - 0.2) = -0.7, DC gain -0.1/0.7
    CHECK_NEAR(dobc::output_reference_gain(V1(0.9), V1(0.1), V1(1.0), V1(-2.0))(0, 0), -7.0, 1e-13);

    // two inputs, two outputs: A = -I, B = I, K = 0: DC gain I, N = I; with C = [1 1; 0 1]
    // N = C^-1 = [1 -1; 0 1]
    Eigen::Matrix2d C2;
    C2 << 1.0, 1.0, 0.0, 1.0;
    const Eigen::MatrixXd N2 = dobc::output_reference_gain(
        -Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity(), C2, Eigen::Matrix2d::Zero());
    Eigen::Matrix2d N2x;
    N2x << 1.0, -1.0, 0.0, 1.0;
    CHECK((N2 - N2x).cwiseAbs().maxCoeff() < 1e-15);

    // singular cases, named
    CHECK_THROWS_NAMING(
        (void)dobc::output_reference_gain(Ai, V2(0, 1), C, Eigen::RowVector2d(0.0, -1.0)),
        "K");  // A + B K has an eigenvalue at 0
    CHECK_THROWS_NAMING((void)dobc::output_reference_gain(V1(0.9), V1(0.1), V1(1.0), V1(1.0),
                                                          dobc::PlantTime::discrete),
                        "K");  // 0.9 + 0.1 = 1: a discrete pole at 1
    CHECK_THROWS_NAMING(
        (void)dobc::output_reference_gain(Ai, V2(0, 1), Eigen::RowVector2d(0.0, 1.0),
                                          Eigen::RowVector2d(-4.0, -4.0)),
        "C");  // the velocity of a double integrator has a DC gain of 0
    const std::string m_c = message_of(
        [&] { (void)dobc::output_reference_gain(A, B, Eigen::Matrix2d::Identity(), K); });
    CHECK(m_c.rfind("dobc: C: ", 0) == 0 && m_c.find("1 x 2") != std::string::npos &&
          m_c.find("got 2 x 2") != std::string::npos);
    CHECK_THROWS_NAMING((void)dobc::output_reference_gain(A, B, C, Eigen::RowVector3d(1, 2, 3)),
                        "K");
    CHECK_THROWS_NAMING(
        (void)dobc::output_reference_gain(Eigen::Matrix<double, 2, 3>::Zero(), B, C, K), "A");
    CHECK_THROWS_NAMING((void)dobc::output_reference_gain(A, Eigen::Vector3d(0, 1, 0), C, K), "B");
    CHECK_THROWS_NAMING((void)dobc::output_reference_gain(A, V2(0, kNan), C, K), "B");
    CHECK_THROWS_NAMING(
        (dobc::StateFeedbackOutputReference<1, 2>(K, Eigen::Matrix<double, 1, 1>(kNan))), "N");
    CHECK_THROWS_NAMING(
        (dobc::StateFeedbackOutputReference<>(Eigen::MatrixXd(K), Eigen::MatrixXd::Ones(2, 1))),
        "N");
  }

  // ---- closed loop: y -> r with zero steady-state offset (and the offset without N) -----------
  {
    const double m = 2.0, c = 0.5, k = 3.0;
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -k / m, -c / m;
    const V2 B(0.0, 1.0 / m);
    const Eigen::RowVector2d C(1.0, 0.0), K(-5.0, -7.5);  // (s + 2)^2
    auto run = [](auto loop) {
      auto sim = dobc::sim::simulate(MassSpringDamper{}, std::move(loop),
                                     dobc::signals::constant(0.0), dobc::signals::constant(1.0));
      V2 x_end = V2::Zero();
      const auto res =
          sim.run_sampled(0.0, 20.0, 1e-2, 4, V2::Zero(), [&](const auto& s) { x_end = s.x; });
      return std::make_pair(res.ok() && res.rejected_samples == 0, x_end);
    };
    const auto with_n = run(dobc::make_loop(dobc::state_feedback_output_reference(A, B, C, K)));
    CHECK(with_n.first);
    CHECK_NEAR(with_n.second(0), 1.0, 1e-10);
    CHECK_NEAR(with_n.second(1), 0.0, 1e-10);
    // u = K (x - [r; 0]) without a feedforward gain: x1 -> k1 / (k + k1) = 5/8
    auto plain = dobc::make_loop(dobc::law<V1, V2, V1>(
        [K](double, const V2& x, const V1& r) { return V1(K * (x - V2(r(0), 0.0))); }));
    const auto without = run(std::move(plain));
    CHECK(without.first);
    CHECK_NEAR(without.second(0), 5.0 / 8.0, 1e-10);
  }

  // ---- StateFeedback<>: run-time sizes checked, rejected samples change nothing ---------------
  {
    const Eigen::MatrixXd K = (Eigen::MatrixXd(1, 2) << -2.0, -3.0).finished();
    dobc::StateFeedback<> sf(K);
    sf.start(0.0, Eigen::VectorXd::Zero(1));
    CHECK(sf.status() == Ss::ok);
    const Eigen::VectorXd y2 = (Eigen::VectorXd(2) << 1.0, 2.0).finished(),
                          r2 = Eigen::VectorXd::Zero(2);
    const Eigen::VectorXd y3 = Eigen::VectorXd::Ones(3), y1 = Eigen::VectorXd::Ones(1);
    const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(1);
    const Eigen::VectorXd y_nan = (Eigen::VectorXd(2) << 1.0, kNan).finished();
    const Eigen::VectorXd y_big = (Eigen::VectorXd(2) << DBL_MAX, DBL_MAX).finished();
    dobc_test::AllocGuard g;
    const Eigen::VectorXd& u = sf.update(0.0, 0.0, y2, r2, u0);
    const bool first_ok = sf.status() == Ss::ok && u(0) == -8.0;
    const double* where = u.data();
    const Eigen::VectorXd& ua = sf.update(0.1, 0.1, y3, r2, u0);  // y has 3 entries
    const Ss s_y3 = sf.status();
    const double ua0 = ua(0);
    sf.update(0.2, 0.1, y2, y3, u0);  // r has 3 entries
    const Ss s_r3 = sf.status();
    sf.update(0.3, 0.1, y1, y1, u0);
    const Ss s_y1 = sf.status();
    const double after_size = sf.update(0.4, 0.1, y_nan, r2, u0)(0);
    const Ss s_nan = sf.status();
    const double after_nan = sf.update(0.5, 0.1, y_big, r2, u0)(0);  // -5 DBL_MAX: -inf
    const Ss s_big = sf.status();
    const long allocs = g.count();
    CHECK(first_ok);
    CHECK(allocs == 0);
    CHECK(s_y3 == Ss::rejected_size && s_r3 == Ss::rejected_size && s_y1 == Ss::rejected_size);
    CHECK(ua.data() == where && ua0 == -8.0);  // the previous command, unchanged
    CHECK(s_nan == Ss::rejected_nonfinite && after_size == -8.0);
    CHECK(s_big == Ss::rejected_nonfinite && after_nan == -8.0);
    CHECK(sf.update(0.6, 0.1, y2, y2, u0)(0) == 0.0 && sf.status() == Ss::ok);
    CHECK(dobc::detail::status_of(sf) == Ss::ok);
    // Snapshot: one-level rollback of the held command and status
    auto snap = sf.snapshot();
    sf.save(snap);
    sf.update(0.7, 0.1, y2, r2, u0);
    sf.update(0.8, 0.1, y3, r2, u0);
    CHECK(sf.status() == Ss::rejected_size);
    sf.restore(snap);
    CHECK(sf.status() == Ss::ok);
    CHECK(sf.update(0.9, 0.1, y_nan, r2, u0)(0) == 0.0);
    // a fixed-size one: the finiteness check holds there too
    dobc::StateFeedback<1, 2> sff(Eigen::RowVector2d(-2.0, -3.0));
    CHECK(sff.update(0.0, 0.0, V2(1.0, 2.0), V2::Zero(), V1::Zero())(0) == -8.0);
    CHECK(sff.update(0.1, 0.1, V2(kNan, 2.0), V2::Zero(), V1::Zero())(0) == -8.0);
    CHECK(sff.status() == Ss::rejected_nonfinite);

    // the output-reference form, run-time sized
    dobc::StateFeedbackOutputReference<> so(K, Eigen::MatrixXd::Constant(1, 1, 8.0));
    const Eigen::VectorXd r1 = Eigen::VectorXd::Ones(1);
    CHECK(so.update(0.0, 0.0, y2, r1, u0)(0) == -8.0 + 8.0);
    CHECK(so.update(0.1, 0.1, y2, r2, u0)(0) == 0.0 && so.status() == Ss::rejected_size);
    CHECK(so.update(0.2, 0.1, y3, r1, u0)(0) == 0.0 && so.status() == Ss::rejected_size);
    CHECK(so.update(0.3, 0.1, y2, Eigen::VectorXd::Constant(1, 2.0), u0)(0) == 8.0);
  }

  // ---- messages: the sizes expected and got (item 18) -----------------------------------------
  {
    CHECK(message_of([] { dobc::StateFeedback<1, 3>(Eigen::MatrixXd::Ones(2, 3)); }) ==
          "dobc: K: must be a nonempty Nu x Ny = 1 x 3 matrix (got 2 x 3)");
    CHECK(message_of([] { dobc::StateFeedback<>(Eigen::MatrixXd(0, 0)); }) ==
          "dobc: K: must be a nonempty Nu x Ny = any x any matrix (got 0 x 0)");
    CHECK(message_of([] {
            dobc::StateFeedbackIntegral<>(Eigen::MatrixXd::Ones(1, 3), Eigen::MatrixXd::Ones(2, 1),
                                          Eigen::MatrixXd::Ones(1, 3));
          }) ==
          "dobc: Ki: must be a nonempty Nu x Ni = 1 x any matrix (as many rows as Kx) (got 2 x 1)");
    CHECK(message_of([] {
            dobc::StateFeedbackIntegral<>(Eigen::MatrixXd::Ones(1, 3), Eigen::MatrixXd::Ones(1, 1),
                                          Eigen::MatrixXd::Ones(1, 2));
          }) ==
          "dobc: Ci: must be a nonempty Ni x Ny = 1 x 3 matrix (as many rows as Ki has "
          "columns, as many columns as Kx) (got 1 x 2)");
    CHECK_THROWS_NAMING((dobc::StateFeedback<1, 2>(Eigen::RowVector2d(1.0, kNan))), "K");
  }

  // ---- StateFeedbackIntegral: all or nothing, sizes, Snapshot ----------------------------------
  {
    using Sfi = dobc::StateFeedbackIntegral<1, 2, 1>;
    const Eigen::RowVector2d Kx(-2.0, -3.0), Ci(1.0, 0.0);
    const V1 Ki(-4.0);
    Sfi c(Kx, Ki, Ci);
    c.start(0.0, V1::Zero());
    const V2 r = V2::Zero();
    c.update(0.0, 0.0, V2(1.0, 0.0), r, V1::Zero());
    c.update(0.1, 0.1, V2(3.0, 0.0), r, V1::Zero());  // eta = 0.1 (1 + 3)/2 = 0.2
    CHECK_NEAR(c.integral()(0), 0.2, 1e-16);
    const double eta = c.integral()(0), u_prev = c.update(0.1, 0.0, V2(3.0, 0.0), r, V1::Zero())(0);
    CHECK_NEAR(u_prev, -6.0 - 0.8, 1e-15);
    // a finite but huge measurement: the command would be -inf: rejected, nothing moves
    const double u_big = c.update(0.2, 0.1, V2(DBL_MAX, 0.0), r, V1::Zero())(0);
    CHECK(c.status() == Ss::rejected_nonfinite);
    CHECK(u_big == u_prev && c.integral()(0) == eta);
    CHECK(c.update(0.2, kNan, V2(3.0, 0.0), r, V1::Zero())(0) == u_prev);  // dt NaN
    CHECK(c.status() == Ss::rejected_nonfinite && c.integral()(0) == eta);
    CHECK(c.update(0.2, -0.1, V2(3.0, 0.0), r, V1::Zero())(0) == u_prev);  // dt < 0
    CHECK(c.status() == Ss::rejected_nonfinite && c.integral()(0) == eta);
    // the next good sample integrates from the last accepted one (e = 3 there): 0.2 (3 + 5)/2
    c.update(0.3, 0.2, V2(5.0, 0.0), r, V1::Zero());
    CHECK(c.status() == Ss::ok);
    CHECK_NEAR(c.integral()(0), 0.2 + 0.8, 1e-15);

    // Snapshot / save / restore: the same numbers as a copy that never took the steps between
    auto snap = c.snapshot();
    c.save(snap);
    const Sfi twin = c;
    c.update(0.4, 0.1, V2(7.0, 1.0), r, V1::Zero());
    c.update(0.5, 0.1, V2(2.0, 1.0), r, V1::Zero());
    c.restore(snap);
    Sfi t2 = twin;
    CHECK(c.integral() == twin.integral() && c.status() == twin.status());
    const double a = c.update(0.4, 0.1, V2(-1.0, 0.5), r, V1::Zero())(0);
    const double b = t2.update(0.4, 0.1, V2(-1.0, 0.5), r, V1::Zero())(0);
    CHECK(a == b && c.integral() == t2.integral());
    // detail::Checkpoint uses the Snapshot (no copy of the gains)
    CHECK(dobc::detail::has_snapshot<Sfi>::value);
    CHECK(dobc::detail::has_snapshot<dobc::StateFeedback<>>::value);

    // run-time sizes: y or r of the wrong size -> rejected_size, eta and the command held
    const Eigen::MatrixXd Kxd = Kx, Kid = Ki, Cid = Ci;
    dobc::StateFeedbackIntegral<> cd(Kxd, Kid, Cid);
    const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(1), r2 = Eigen::VectorXd::Zero(2);
    cd.start(0.0, u0);
    cd.update(0.0, 0.0, Eigen::VectorXd::Ones(2), r2, u0);
    const double ud = cd.update(0.1, 0.1, Eigen::VectorXd::Ones(2), r2, u0)(0);
    const Eigen::VectorXd one2 = Eigen::VectorXd::Ones(2), one3 = Eigen::VectorXd::Ones(3),
                          zero1 = Eigen::VectorXd::Zero(1);
    dobc_test::AllocGuard g;
    const double u3 = cd.update(0.2, 0.1, one3, r2, u0)(0);
    const Ss s3 = cd.status();
    const double ur = cd.update(0.2, 0.1, one2, zero1, u0)(0);
    const Ss sr = cd.status();
    cd.update(0.2, 0.1, one2, r2, u0);
    const long allocs = g.count();
    CHECK(allocs == 0);
    CHECK(s3 == Ss::rejected_size && sr == Ss::rejected_size && u3 == ud && ur == ud);
    CHECK_NEAR(cd.integral()(0), 0.2, 1e-16);  // two accepted intervals of 0.1 with e1 = 1
    CHECK(cd.status() == Ss::ok);

    // in the loop (issue 27 item 3): y = DBL_MAX is held by the loop, and the integral survives
    auto loop = dobc::make_loop(Sfi(Kx, Ki, Ci));
    loop.start(0.0, V1::Zero());
    loop.update(0.0, V2(1.0, 0.0), r);
    loop.update(0.1, V2(1.0, 0.0), r);
    const double eta_l = loop.controller().integral()(0);
    const double u_l = loop.applied()(0);
    loop.update(0.2, V2(DBL_MAX, 0.0), r);
    CHECK(loop.status() != Ss::ok);
    CHECK(loop.controller().integral()(0) == eta_l && loop.applied()(0) == u_l);
    loop.update(0.3, V2(1.0, 0.0), r);
    CHECK(loop.status() == Ss::ok && std::isfinite(loop.controller().integral()(0)));
  }

  return dobc_test::report("test_state_feedback");
}
