// Float run-time path, second slice (issue 29): FrequencyDob<Nzy, Nzu, float>, the observer
// bank of float observers, GeneralizedEso<..., float>, OutputDo<..., float> (docs/precision.md).
//  1. Each on a book loop, run in double and in float (the float loop behind
//     dobc::DoubleBoundary in the same double simulator; the plant stays double):
//     - FrequencyDob: the model (2.12) of Fig. 2.5 (non-minimum phase, dead time 0.1 s), the
//       sampled DOB bank of Fig. 2.5 (lambda = 0.02, 0.2, 2; Ts = 1 ms), d = 3 from 2 s, and a
//       known input u = 0.5 sin(0.7 t) (so that the u path and its delay line carry a signal);
//     - GESO: Example (6.30) with the GESO-based law (6.14) (Kx = [-23, -5], GESO poles at -5,
//       K_d of (6.15)), sampled at Ts = 1 ms, w = 1 from 6 s.
//     The float trajectory (y, u, d_hat) stays within the stated tolerance of the double one.
//  2. The tolerance is one the naive float form fails: the double run's (u, y) fed to the
//     double observer, to the library's float observer (the increment form) and to the direct
//     form z = Phi z + Gamma w in float (the same discretisation, cast): the naive error is above
//     the tolerance (the slow Q-filter, lambda = 2 at Ts = 1 ms: pole 1 - 5e-4; the GESO at
//     omega_o Ts = 5e-3), the library's below it.
//  3. Float instances pass the observer conformance checks (tests/support/conformance.hpp:
//     allocation-free step, all-or-nothing rejection, catch-up, snapshot; fixed and run-time
//     sizes agree), the float composites the controller contract, and Loop::update allocates
//     nothing per sample in float.
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <vector>

#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/state_feedback.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/geso.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/observers/bank.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/geso.hpp"
#include "dobc/observers/output_do.hpp"
#include "dobc/plants/example_2_12.hpp"
#include "dobc/plants/example_6_30.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/conformance.hpp"
#include "support/controller_contract.hpp"

namespace {

template <class S>
using V1 = Eigen::Matrix<S, 1, 1>;
template <class S>
using V2 = Eigen::Matrix<S, 2, 1>;
template <class S>
using V3 = Eigen::Matrix<S, 3, 1>;

using dobc_test::rel_diff;

// One recorded run: y, the applied u, and d_hat of each of the nd estimates, at every sample.
struct Run {
  std::vector<double> y, u;
  std::vector<std::vector<double>> dh;
  bool ok = false;
};
template <class Plant, class LoopT, class D, class R, class X>
Run run(const Plant& p, LoopT loop, D d, R r, double Ts, double T, int substeps, const X& x0, int nd,
        double input_delay = 0.0) {
  auto sim = dobc::sim::simulate(p, std::move(loop), std::move(d), std::move(r));
  if (input_delay > 0.0) sim.input_delay(input_delay);
  Run out;
  out.dh.resize(static_cast<std::size_t>(nd));
  const auto res = sim.run_sampled(0.0, T, Ts, substeps, x0, [&](const auto& s) {
    out.y.push_back(s.y_meas(0));
    out.u.push_back(s.u(0));
    const auto& e = s.loop->controller().disturbance_estimate();
    for (int i = 0; i < nd; ++i) out.dh[static_cast<std::size_t>(i)].push_back(static_cast<double>(e(i)));
  });
  out.ok = res.ok() && res.rejected_samples == 0;
  return out;
}

// The observer replayed on a run's (u, y): step k = 1.. with the input applied at k - 1 and y_k
// (what the composite does), the inputs rounded to float for every replay (unless round is
// false), so that the replays differ only by the observer's own arithmetic. d_hat(0) at every
// sample.
template <class Obs>
std::vector<double> replay(Obs obs, const Run& r, double Ts, bool round = true) {
  using S = typename Obs::Disturbance::Scalar;
  std::vector<double> out{static_cast<double>(obs.disturbance_estimate()(0))};
  auto in = [round](double v) { return static_cast<S>(round ? static_cast<double>(static_cast<float>(v)) : v); };
  for (std::size_t k = 1; k < r.y.size(); ++k) {
    if (obs.step(Ts, V1<S>(in(r.u[k - 1])), V1<S>(in(r.y[k]))) != dobc::StepStatus::ok) out.push_back(NAN);
    else out.push_back(static_cast<double>(obs.disturbance_estimate()(0)));
  }
  return out;
}

// The naive float FrequencyDob: the direct form of the same discretisation (lti::c2d_hold of
// the y filter, lti::c2d_zoh_delayed of the u filter, as FrequencyDob::discretize computes
// them), every matrix cast to float: t_y = Phi_y z_y + G_y0 y_{k-1} + L_y y_k,
// t_u = Phi_u z_u + G_early u_early + G_late u_late, d_hat = C_y t_y + D_y y - C_u t_u.
template <class Dob>
std::vector<double> replay_naive_fdob(const Dob& d, const Run& r, double Ts) {
  const auto& sy = d.y_filter();
  const auto& su = d.u_filter();
  const dobc::lti::HoldDiscretization hy =
      dobc::lti::c2d_hold(sy.A, Eigen::MatrixXd(sy.A.rows(), 0), Eigen::MatrixXd(sy.B), Ts);
  const dobc::lti::DelayedZohDiscretization du = dobc::lti::c2d_zoh_delayed(su.A, su.B, Ts, d.delay());
  const Eigen::MatrixXf Py = hy.Phi.cast<float>(), Pu = du.Phi.cast<float>();
  const Eigen::VectorXf Gy0 = hy.Gamma_w_previous().col(0).cast<float>(), Ly = hy.Lambda_w.col(0).cast<float>();
  const Eigen::VectorXf Ge = du.Gamma_early.col(0).cast<float>(), Gl = du.Gamma_late.col(0).cast<float>();
  const Eigen::RowVectorXf Cy = sy.C.row(0).template cast<float>(), Cu = su.C.row(0).template cast<float>();
  const float Dy = static_cast<float>(sy.D(0, 0));
  Eigen::VectorXf zy = Eigen::VectorXf::Zero(Py.rows()), zu = Eigen::VectorXf::Zero(Pu.rows());
  std::deque<float> hist(static_cast<std::size_t>(du.m), 0.0f);  // u_{k-m} .. u_{k-1}
  float ue = 0.0f, yp = static_cast<float>(r.y[0]);
  bool have_prev = false;
  std::vector<double> out{0.0};
  for (std::size_t k = 1; k < r.y.size(); ++k) {
    const float u = static_cast<float>(r.u[k - 1]), y = static_cast<float>(r.y[k]);
    if (!have_prev) yp = y;
    float ul = u;
    if (du.m > 0) {
      ul = hist.front();
      hist.pop_front();
      hist.push_back(u);
    }
    const Eigen::VectorXf ty = Py * zy + Gy0 * yp + Ly * y;
    const Eigen::VectorXf tu = Pu * zu + Ge * ue + Gl * ul;
    zy = ty;
    zu = tu;
    ue = ul;
    yp = y;
    have_prev = true;
    out.push_back(Cy.dot(zy) + Dy * y - Cu.dot(zu));
  }
  return out;
}

// The naive float GESO: z = Phi z + Gamma_u u + Gamma_y0 y_{k-1} + Lambda_y y_k in float (the
// discretisation lti::c2d_hold(A_e, Bbar, L, Ts) of GeneralizedEso::discretize, cast).
template <class G>
std::vector<double> replay_naive_geso(const G& g, const Run& r, double Ts, double y0) {
  const dobc::lti::HoldDiscretization h = dobc::lti::c2d_hold(
      Eigen::MatrixXd(g.error_matrix()), Eigen::MatrixXd(g.extended_Bu()), Eigen::MatrixXd(g.gain()), Ts);
  const Eigen::Matrix3f P = h.Phi.cast<float>();
  const Eigen::Vector3f Gu = h.Gamma_u.cast<float>(), G0 = h.Gamma_w_previous().cast<float>(),
                        L = h.Lambda_w.cast<float>();
  Eigen::Vector3f z(static_cast<float>(y0), 0.0f, 0.0f);  // initialize(y0): x_hat = C^+ y0
  float yp = static_cast<float>(y0);
  std::vector<double> out{0.0};
  for (std::size_t k = 1; k < r.y.size(); ++k) {
    const float y = static_cast<float>(r.y[k]);
    const Eigen::Vector3f t = P * z + Gu * static_cast<float>(r.u[k - 1]) + G0 * yp + L * y;
    z = t;
    yp = y;
    out.push_back(z(2));
  }
  return out;
}

// The rounding model of an increment-form filter z_k = z_{k-1} + inc_k in float (the GESO): the
// sum is rounded once per sample, an error delta_k with |delta_k,i| <= ulp(z_i)/2 <= eps_f |z_i|/2,
// independent from sample to sample (a uniform error of variance eps_f^2 z_i^2 / 12), and the
// filter carries it on as e_k = Phi e_{k-1} + delta_k. The estimate's (row r) error then has the
// standard deviation eps_f * sigma with sigma^2 = sum_j sum_i ((Phi^j)_{r,i} zmax_i)^2 / 12; a
// second source g * dy_k (the measurement rounded to float at the loop's boundary, |dy| <=
// eps_f ymax / 2) adds sum_j ((Phi^j g)_r ymax)^2 / 12. Returned: sigma over max |z_r| (the
// conditioning in units of eps_f). The naive direct form adds the rounding of Phi itself to float,
// an error that does not average out: the filter sums it with gain ~ 1 / (1 - pole).
double increment_rounding_kappa(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& zmax, Eigen::Index r,
                                const Eigen::VectorXd& g, double ymax) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(Phi.rows(), Phi.cols());
  double s2 = 0.0;
  for (int j = 0; j < 200000; ++j) {
    const double term = P.row(r).cwiseProduct(zmax.transpose()).squaredNorm() + std::pow(P.row(r).dot(g) * ymax, 2);
    s2 += term / 12.0;
    if (j > 100 && term < 1e-16 * s2) break;
    P = Phi * P;
  }
  return std::sqrt(s2) / zmax(r);
}

// The conditioning of d_hat = C_y z_y + D_y y - C_u z_u on a run: max over the samples of
// |C_y| |z_y| + |D_y y| + |C_u| |z_u| (the size of the terms that cancel) over max |d_hat|. A
// float evaluation of the output map alone is wrong by about FLT_EPSILON times this relative
// (the states are right to float precision of their own size in the increment form).
template <class Dob>
double output_conditioning(Dob obs, const Run& r, double Ts) {
  const Eigen::RowVectorXd Cy = obs.y_filter().C.row(0).cwiseAbs(), Cu = obs.u_filter().C.row(0).cwiseAbs();
  const double Dy = std::abs(obs.y_filter().D(0, 0));
  const Eigen::Index ny = Cy.size();
  double terms = 0.0, dmax = 0.0;
  for (std::size_t k = 1; k < r.y.size(); ++k) {
    obs.step(Ts, V1<double>(r.u[k - 1]), V1<double>(r.y[k]));
    const auto& z = obs.state();
    terms = std::max(terms, Cy.dot(z.head(ny).cwiseAbs()) + Dy * std::abs(r.y[k]) +
                                Cu.dot(z.tail(z.size() - ny).cwiseAbs()));
    dmax = std::max(dmax, std::abs(obs.disturbance_estimate()(0)));
  }
  return terms / dmax;
}

// ---- Fig. 2.5: (2.12) with the sampled DOB bank ----------------------------------------------
constexpr double kTs25 = 1e-3, kT25 = 20.0;
const double kLambdas[3] = {0.02, 0.2, 2.0};
template <class S>
using Fdob = dobc::FrequencyDob<2, 2, S>;
template <class S>
Fdob<S> fdob(double lambda) {
  return Fdob<S>(dobc::plants::Example2_12().nominal(), dobc::q_binomial(1, lambda), kTs25);
}
template <class S>
auto fig25_loop() {
  auto bank = dobc::make_observer_bank<V1<S>, V1<S>>(dobc::channel(fdob<S>(kLambdas[0])),
                                                     dobc::channel(fdob<S>(kLambdas[1])),
                                                     dobc::channel(fdob<S>(kLambdas[2])));
  auto input = dobc::law<V1<S>, V1<S>, S>(
      [](double t, const V1<S>&, S) { return V1<S>(static_cast<S>(0.5 * std::sin(0.7 * t))); });
  return dobc::make_loop(dobc::make_dobc(std::move(bank), std::move(input), Eigen::Matrix<double, 1, 3>::Zero().eval()));
}

// ---- Example (6.30) with the GESO-based law (6.14), sampled ---------------------------------
constexpr double kTs6 = 1e-3, kT6 = 12.0;
template <class S>
using Geso = dobc::GeneralizedEso<2, 1, 1, 1, S>;
using P630 = dobc::plants::Example6_30;
template <class S>
Geso<S> geso(double Ts = kTs6) {
  const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P630::A(), P630::bd(), P630::C(), 5.0);
  Geso<S> g(P630::A(), P630::bu(), P630::bd(), P630::C(), L, Ts);
  g.initialize(V1<S>::Zero(), 0.0);
  return g;
}
const Eigen::RowVector2d kKx(-23.0, -5.0);
template <class S>
auto ch6_loop() {
  const double kd = dobc::design::compensation_gain(P630::A(), P630::bu(), P630::C(), kKx, P630::bd())(0, 0);
  return dobc::make_loop(dobc::make_dobc_estimated(geso<S>(), dobc::state_feedback<S>(kKx), kd));
}
struct ZeroReference {
  Eigen::Vector2d operator()(double) const { return Eigen::Vector2d::Zero(); }
  double next_breakpoint(double) const { return dobc::signals::never; }
};

void print(const char* name, double y, double u, double dh) {
  std::printf("%s: float vs double, relative max error: y %.3g, u %.3g, d_hat %.3g\n", name, y, u, dh);
}

}  // namespace

// The stated tolerances (docs/precision.md): relative max error of the float observer's d_hat
// against the double one on the replay (the same float-rounded inputs). FrequencyDob:
// kFdobFactor FLT_EPSILON times the output map's conditioning (output_conditioning: 1/lambda
// grows the terms that cancel); GESO: kGesoFactor FLT_EPSILON times the increment form's
// rounding conditioning (increment_rounding_kappa: the standard deviation of the accumulated
// per-sample rounding; 6 standard deviations, a bound a Gaussian exceeds with probability 2e-9
// per sample).
constexpr double kFdobFactor = 10.0;  // measured 2.0 (lambda = 0.02), 5.6 (0.2), 3.3 (2)
constexpr double kGesoFactor = 6.0;

int main() {
  namespace sig = dobc::signals;

  // ---- 1 + 2: FrequencyDob, Fig. 2.5 -------------------------------------------------------
  {
    using P = dobc::plants::Example2_12;
    const P plant;
    const auto dist = sig::shifted(sig::step(2.0, 3.0), plant.p.tau);
    const Run d = run(plant, fig25_loop<double>(), dist, sig::constant(0.0), kTs25, kT25, 4, P::State::Zero(), 3,
                      plant.p.tau);
    const Run f = run(plant, dobc::double_boundary(fig25_loop<float>()), dist, sig::constant(0.0), kTs25, kT25, 4,
                      P::State::Zero(), 3, plant.p.tau);
    CHECK(d.ok && f.ok);
    const double ey = rel_diff(f.y, d.y), eu = rel_diff(f.u, d.u);
    double tol[3];
    for (int i = 0; i < 3; ++i) {
      const double kappa = output_conditioning(fdob<double>(kLambdas[i]), d, kTs25);
      tol[i] = kFdobFactor * FLT_EPSILON * kappa;
      const double e = rel_diff(f.dh[static_cast<std::size_t>(i)], d.dh[static_cast<std::size_t>(i)]);
      char name[128];
      std::snprintf(name, sizeof name,
                    "Fig. 2.5 FrequencyDob<2, 2> bank, lambda = %g, Ts = 1 ms (conditioning %.3g, tolerance %.3g)",
                    kLambdas[i], kappa, tol[i]);
      print(name, ey, eu, e);
      CHECK_LT(e, tol[i]);
    }
    CHECK_LT(ey, 1e-6);  // u and y: the known input and the plant (no feedback of d_hat)
    CHECK_LT(eu, 1e-6);
    // the book's result survives float: d_hat -> d = 3 (Q(0) = Gn+(0) = 1) for lambda = 0.02
    CHECK(std::abs(f.dh[0].back() - 3.0) < 1e-4);
    // replays (lambda = 2: the pole of Q Gn+ at 1 - Ts/lambda = 1 - 5e-4)
    const std::vector<double> rd0 = replay(fdob<double>(2.0), d, kTs25, false);
    CHECK(rel_diff(rd0, d.dh[2]) == 0.0);  // the replay is the loop's observer, bit for bit
    for (int i : {2, 0}) {
      const double lam = kLambdas[i];
      const std::vector<double> rd = replay(fdob<double>(lam), d, kTs25);
      const double e_lib = rel_diff(replay(fdob<float>(lam), d, kTs25), rd);
      const double e_naive = rel_diff(replay_naive_fdob(fdob<double>(lam), d, kTs25), rd);
      std::printf("Fig. 2.5 replay, lambda = %g: d_hat error, increment form %.3g, direct form %.3g\n", lam,
                  e_lib, e_naive);
      CHECK_LT(e_lib, tol[i]);
      // lambda = 2 (pole 1 - 5e-4): the naive float form fails the tolerance; lambda = 0.02
      // (pole 1 - 0.05): the output map's cancellation dominates both forms
      if (i == 2) CHECK_LT(tol[i], e_naive);
    }
  }

  // ---- 1 + 2: GESO, Example (6.30) -----------------------------------------------------------
  {
    const auto w = sig::step(6.0, 1.0);
    const Run d = run(P630(), ch6_loop<double>(), w, ZeroReference{}, kTs6, kT6, 1, Eigen::Vector2d::Zero().eval(), 1);
    const Run f = run(P630(), dobc::double_boundary(ch6_loop<float>()), w, ZeroReference{}, kTs6, kT6, 1,
                      Eigen::Vector2d::Zero().eval(), 1);
    CHECK(d.ok && f.ok);
    const double ey = rel_diff(f.y, d.y), eu = rel_diff(f.u, d.u), ed = rel_diff(f.dh[0], d.dh[0]);
    print("Ex. 6.30 GESO (poles -5) + (6.14), Ts = 1 ms", ey, eu, ed);
    // the derived tolerance: the sizes of the GESO's states on the double run, its Phi (double)
    Eigen::VectorXd zmax = Eigen::VectorXd::Zero(3);
    double ymax = 0.0;
    {
      auto g = geso<double>();
      for (std::size_t k = 1; k < d.y.size(); ++k) {
        g.step(kTs6, V1<double>(d.u[k - 1]), V1<double>(d.y[k]));
        zmax = zmax.cwiseMax(g.state().cwiseAbs());
        ymax = std::max(ymax, std::abs(d.y[k]));
      }
    }
    const auto g0 = geso<double>();
    const dobc::lti::HoldDiscretization h = dobc::lti::c2d_hold(
        Eigen::MatrixXd(g0.error_matrix()), Eigen::MatrixXd(g0.extended_Bu()), Eigen::MatrixXd(g0.gain()), kTs6);
    const double kappa_replay = increment_rounding_kappa(h.Phi, zmax, 2, Eigen::VectorXd::Zero(3), 0.0);
    const double kappa_loop = increment_rounding_kappa(h.Phi, zmax, 2, h.Gamma_w.col(0), ymax);
    const double tol_replay = kGesoFactor * FLT_EPSILON * kappa_replay;
    const double tol_loop = kGesoFactor * FLT_EPSILON * kappa_loop;
    std::printf("Ex. 6.30 GESO rounding conditioning: replay %.4g, loop (with y rounded) %.4g; tolerances %.3g, "
                "%.3g; measured loop d_hat %.3g eps_f sigma\n",
                kappa_replay, kappa_loop, tol_replay, tol_loop, ed / (FLT_EPSILON * kappa_loop));
    CHECK_LT(ey, 3e-5);
    CHECK_LT(eu, 3e-6);
    CHECK_LT(ed, tol_loop);
    const std::vector<double> rd0 = replay(geso<double>(), d, kTs6, false);
    CHECK(rel_diff(rd0, d.dh[0]) == 0.0);
    const std::vector<double> rd = replay(geso<double>(), d, kTs6);
    const double e_lib = rel_diff(replay(geso<float>(), d, kTs6), rd);
    const double e_naive = rel_diff(replay_naive_geso(geso<double>(), d, kTs6, 0.0), rd);
    std::printf("Ex. 6.30 replay: d_hat error, increment form %.3g (%.3g eps_f sigma), direct form %.3g (%.3g)\n",
                e_lib, e_lib / (FLT_EPSILON * kappa_replay), e_naive, e_naive / (FLT_EPSILON * kappa_replay));
    CHECK_LT(e_lib, tol_replay);
    CHECK_LT(tol_replay, e_naive);
  }

  // ---- 3: conformance, contract, allocations -----------------------------------------------
  {
    const double Ts = kTs25;
    auto ff = fdob<float>(0.2);
    dobc_test::check_observer_conformance("FrequencyDob<2, 2, float>", ff, Ts, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_catch_up("FrequencyDob<2, 2, float>", ff, Ts, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_snapshot("FrequencyDob<2, 2, float>", ff, Ts, [](int k) { return V1<float>(0.1f * k); },
                              [](int k) { return V1<float>(1.0f + 0.01f * k); }, 200);
    using FD = dobc::FrequencyDob<Eigen::Dynamic, Eigen::Dynamic, float>;
    FD fd(dobc::plants::Example2_12().nominal(), dobc::q_binomial(1, 0.2), Ts);
    using VXf = Eigen::VectorXf;
    dobc_test::check_observer_conformance("FrequencyDob<Dynamic, float>", fd, Ts, VXf::Constant(1, 0.3f),
                                          VXf::Constant(1, 1.1f));
    dobc_test::check_catch_up("FrequencyDob<Dynamic, float>", fd, Ts, VXf::Constant(1, 0.3f),
                              VXf::Constant(1, 1.1f));
    dobc_test::check_fixed_dynamic_agreement(
        "FrequencyDob<2, 2 / Dynamic, float>", ff, fd, Ts, [](int k) { return V1<float>(0.01f * k); },
        [](int k) { return V1<float>(1.0f + 0.001f * k); }, [](int k) { return VXf::Constant(1, 0.01f * k); },
        [](int k) { return VXf::Constant(1, 1.0f + 0.001f * k); }, 300, 1e-5);
    // the FOPDT DOB of Chapters 10-11 (FrequencyDob<1, 1>) in float, with a fractional delay
    dobc::FrequencyDob<1, 1, float> fo(dobc::fopdt(9.98, 11.965, 1.8), dobc::q_binomial(1, 0.3), 0.25e-1 * 1.3);
    dobc_test::check_observer_conformance("FrequencyDob<1, 1, float> FOPDT", fo, 0.25e-1 * 1.3, V1<float>(0.3f),
                                          V1<float>(1.1f));
    dobc_test::check_catch_up("FrequencyDob<1, 1, float> FOPDT", fo, 0.25e-1 * 1.3, V1<float>(0.3f),
                              V1<float>(1.1f));
    // the double DOB keeps its direct form (Phi), the float one stores Phi - I (computed in
    // double: its entry -5.0e-4 + ... to float precision of its own size, not of 1)
    CHECK(std::abs(fdob<double>(2.0).sampled_u_transition()(0, 0) - 1.0 -
                   static_cast<double>(fdob<float>(2.0).sampled_u_transition()(0, 0))) < 1e-9);

    auto gf = geso<float>();
    dobc_test::check_observer_conformance("GeneralizedEso<2, 1, 1, 1, float>", gf, kTs6, V1<float>(0.3f),
                                          V1<float>(1.1f));
    dobc_test::check_catch_up("GeneralizedEso<2, 1, 1, 1, float>", gf, kTs6, V1<float>(0.3f), V1<float>(1.1f));
    dobc_test::check_snapshot("GeneralizedEso<2, 1, 1, 1, float>", gf, kTs6,
                              [](int k) { return V1<float>(0.1f * k); },
                              [](int k) { return V1<float>(1.0f + 0.01f * k); }, 50);
    const Eigen::Vector3d L = dobc::design::geso_bandwidth_gain(P630::A(), P630::bd(), P630::C(), 5.0);
    dobc::GeneralizedEso<Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, float> gd(
        Eigen::MatrixXd(P630::A()), Eigen::MatrixXd(P630::bu()), Eigen::MatrixXd(P630::bd()),
        Eigen::MatrixXd(P630::C()), Eigen::MatrixXd(L), kTs6);
    gd.initialize(VXf::Zero(1), 0.0);
    dobc_test::check_observer_conformance("GeneralizedEso<Dynamic, float>", gd, kTs6, VXf::Constant(1, 0.3f),
                                          VXf::Constant(1, 1.1f));
    dobc_test::check_fixed_dynamic_agreement(
        "GeneralizedEso<fixed / Dynamic, float>", gf, gd, kTs6, [](int k) { return V1<float>(0.01f * k); },
        [](int k) { return V1<float>(1.0f + 0.001f * k); }, [](int k) { return VXf::Constant(1, 0.01f * k); },
        [](int k) { return VXf::Constant(1, 1.0f + 0.001f * k); }, 300, 1e-5);

    // OutputDo (15.10) in float: d_hat = y - C x - D u, against double
    {
      Eigen::Matrix<double, 1, 2> C(1.0, 0.5);
      Eigen::Matrix<double, 1, 1> D(0.25);
      dobc::OutputDo<2, 1, 1, float> of(C, D);
      dobc::OutputDo<2, 1, 1> od(C, D);
      dobc_test::check_observer_conformance("OutputDo<2, 1, 1, float>", of, Ts, V1<float>(0.3f),
                                            V3<float>(1.1f, -0.2f, 2.0f));
      double e = 0.0;
      for (int k = 0; k < 100; ++k) {
        const V3<float> m(std::sin(0.1f * k), std::cos(0.1f * k), 1.0f + 0.01f * k);
        const V1<float> u(0.1f * k);
        CHECK(of.step(Ts, u, m) == dobc::StepStatus::ok && od.step(Ts, u.cast<double>(), m.cast<double>()) ==
                                                                     dobc::StepStatus::ok);
        e = std::max(e, std::abs(static_cast<double>(of.disturbance_estimate()(0)) - od.disturbance_estimate()(0)));
      }
      CHECK_LT(e, 4.0 * FLT_EPSILON * 4.0);  // |y| + |C x| + |D u| <= 4: a few roundings of that size
    }

    // the bank of float observers: the observer checks, and the composite's contract
    auto bank = dobc::make_observer_bank<V1<float>, V1<float>>(dobc::channel(fdob<float>(0.02)),
                                                               dobc::channel(fdob<float>(2.0)));
    static_assert(std::is_same<decltype(bank)::Scalar, float>::value, "the bank's scalar is its observers'");
    dobc_test::check_snapshot("ObserverBank<FrequencyDob float x2>", bank, Ts,
                              [](int k) { return V1<float>(0.1f * k); },
                              [](int k) { return V1<float>(1.0f + 0.01f * k); }, 50);
    std::vector<V1<float>> ys;
    for (int k = 0; k < 40; ++k) ys.push_back(V1<float>(1.0f + 0.05f * std::sin(0.3f * k)));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto c25 = fig25_loop<float>().controller();
    dobc_test::check_bad_sample_skipped("Fig. 2.5 bank composite, float, NaN", c25, V1<float>::Zero(), Ts, ys,
                                        0.0f, 10, V1<float>(nan), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("Fig. 2.5 bank composite, float, FLT_MAX", c25, V1<float>::Zero(), Ts, ys,
                                        0.0f, 10, V1<float>(FLT_MAX), dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("Fig. 2.5 bank composite, float", c25, V1<float>::Zero(), Ts, ys, 0.0f, 20);
    auto c6 = ch6_loop<float>().controller();
    dobc_test::check_bad_sample_skipped("GESO + (6.14), float, NaN", c6, V1<float>::Zero(), kTs6, ys,
                                        V2<float>::Zero().eval(), 10, V1<float>(nan),
                                        dobc::StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("GESO + (6.14), float", c6, V1<float>::Zero(), kTs6, ys, V2<float>::Zero().eval(),
                                  20);

    // allocations per sample in float: both loops
    auto l25 = fig25_loop<float>();
    auto l6 = ch6_loop<float>();
    l25.start(0.0);
    l6.start(0.0);
    long a = 0;
    {
      dobc_test::AllocGuard g;
      float sink = 0.0f;
      for (int k = 0; k < 2000; ++k) {
        const V1<float> y(static_cast<float>(1.0 + 0.1 * std::sin(1e-3 * k)));
        sink += l25.update(k * Ts, y, 0.0f)(0);
        sink += l6.update(k * kTs6, y, V2<float>::Zero())(0);
      }
      a = g.count();
      CHECK(std::isfinite(sink));
    }
    CHECK(a == 0);
  }
  return dobc_test::report("test_float_observers");
}
