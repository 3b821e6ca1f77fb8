// ns per sampled step() of the linear observers of Chapter 2, fixed vs dynamic sizes, each
// beside a hand-written equivalent in the same binary (the same update written as plain loops
// over run-time sizes, on the observer's own matrices), with the ratios printed:
//   dyn/fixed  = dobc dynamic step / dobc fixed step       (issue 8: within 1.5x)
//   fixed/hand, dyn/hand = dobc step / hand-written loop (ESO and LinearDo)
// and a consistency column (the hand-written result must equal dobc's to rounding).
// Usage: bench_linear_observers [--repeats N] [--scale S]
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"

namespace {
// y = M x (+ y) over run-time sizes, column-major, as a person would write it
void mv(const double* M, long r, long c, const double* x, double* y, bool acc) {
  if (!acc)
    for (long i = 0; i < r; ++i) y[i] = 0.0;
  for (long j = 0; j < c; ++j)
    for (long i = 0; i < r; ++i) y[i] += M[i + j * r] * x[j];
}
void line(const char* name, double fixed_ns, double dyn_ns, double hand_ns, double diff) {
  std::printf("%-34s fixed %7.2f  dynamic %7.2f  hand %7.2f ns/step   dyn/fixed %.2f  "
              "fixed/hand %.2f  dyn/hand %.2f   |dobc - hand| %.1e\n",
              name, fixed_ns, dyn_ns, hand_ns, dyn_ns / fixed_ns, fixed_ns / hand_ns,
              dyn_ns / hand_ns, diff);
}
}  // namespace

int main(int argc, char** argv) {
  const dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(100000 * args.scale);
  using V1 = Eigen::Matrix<double, 1, 1>;
  const double Ts = 1e-3;
  // inputs tabulated before the timed regions (as in bench_nonlinear_observers): the timings
  // are the steps, not std::sin
  std::vector<double> sin_k(n), cos_k(n);
  for (long k = 0; k < n; ++k) {
    sin_k[k] = std::sin(1e-3 * k);
    cos_k[k] = std::cos(1e-3 * k);
  }

  // ---- LinearEso, n = 2, exact ZOH -------------------------------------------------------
  {
    auto fx = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts);
    auto dy = dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::exact_zoh, 2);
    auto run = [&](auto& eso) {
      return dobc_bench::measure([&] {
        for (long k = 0; k < n; ++k) {
          eso.step(Ts, V1(sin_k[k]), V1(cos_k[k]));
          dobc_bench::do_not_optimize(eso.state());
        }
      }, n, args.repeats);
    };
    const Eigen::MatrixXd Ad = fx.Ad();
    const Eigen::VectorXd Bd = fx.Bd(), Lc = fx.discrete_gain();
    std::vector<double> z(3, 0.0), zp(3);
    const long m = 3;
    auto hand = dobc_bench::measure([&] {
      for (long k = 0; k < n; ++k) {
        const double u = sin_k[k], y = cos_k[k];
        mv(Ad.data(), m, m, z.data(), zp.data(), false);
        for (long i = 0; i < m; ++i) zp[i] += Bd(i) * u;
        const double e = y - zp[0];
        bool fin = true;
        for (long i = 0; i < m; ++i) {
          zp[i] += Lc(i) * e;
          fin = fin && std::isfinite(zp[i]);
        }
        if (fin) z.swap(zp);
        dobc_bench::do_not_optimize(z);
      }
    }, n, args.repeats);
    const auto rf = run(fx), rd = run(dy);
    double diff = 0.0;
    for (long i = 0; i < m; ++i) diff = std::max(diff, std::abs(z[i] - fx.state()(i)));
    line("LinearEso n=2 exact_zoh", rf.median_ns, rd.median_ns, hand.median_ns, diff);
    auto eu = dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::forward_euler);
    auto eud = dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::forward_euler, 2);
    const auto ref = run(eu), red = run(eud);
    std::printf("%-34s fixed %7.2f  dynamic %7.2f ns/step   dyn/fixed %.2f\n", "LinearEso n=2 forward_euler",
                ref.median_ns, red.median_ns, red.median_ns / ref.median_ns);
  }

  // ---- LinearDo, nx = 2, nu = 1, nd = 2 --------------------------------------------------
  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    dobc::LinearDo<2, 1, 2> fx(A, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(),
                               20.0 * Eigen::Matrix2d::Identity(), Ts);
    dobc::LinearDo<> dy(Eigen::MatrixXd(A), Eigen::MatrixXd(Eigen::Vector2d(0, 1)),
                        Eigen::MatrixXd::Identity(2, 2), 20.0 * Eigen::MatrixXd::Identity(2, 2), Ts);
    auto run = [&](auto& obs, auto u, auto x) {
      return dobc_bench::measure([&] {
        for (long k = 0; k < n; ++k) {
          x(0) = sin_k[k];
          obs.step(Ts, u, x);
          dobc_bench::do_not_optimize(obs.disturbance_estimate());
        }
      }, n, args.repeats);
    };
    const auto rf = run(fx, V1(0.5), Eigen::Vector2d(0.1, 0.2));
    const auto rd = run(dy, Eigen::VectorXd(V1(0.5)), Eigen::VectorXd(Eigen::Vector2d(0.1, 0.2)));
    // hand-written: the same discretisation (Phi, Gam_u, Gam_x0, Lam_x from c2d_hold)
    const Eigen::MatrixXd F = fx.error_matrix();
    const Eigen::MatrixXd Gx = -(fx.gain() * (Eigen::Matrix2d::Identity() * fx.gain() + A));
    const Eigen::MatrixXd Gu = -(fx.gain() * Eigen::Vector2d(0, 1));
    const auto h = dobc::lti::c2d_hold(F, Gu, Gx, Ts);
    const Eigen::MatrixXd G0 = h.Gamma_w - h.Lambda_w, L = fx.gain();
    std::vector<double> z(2, 0.0), t(2), e(2), xp(2), x{0.1, 0.2};
    bool have = false;
    const double u = 0.5;
    auto hand = dobc_bench::measure([&] {
      for (long k = 0; k < n; ++k) {
        x[0] = sin_k[k];
        if (!have) xp = x;
        mv(h.Phi.data(), 2, 2, z.data(), t.data(), false);
        for (long i = 0; i < 2; ++i) t[i] += h.Gamma_u(i, 0) * u;
        mv(G0.data(), 2, 2, xp.data(), t.data(), true);
        mv(h.Lambda_w.data(), 2, 2, x.data(), t.data(), true);
        e = t;
        mv(L.data(), 2, 2, x.data(), e.data(), true);
        z.swap(t);
        xp = x;
        have = true;
        dobc_bench::do_not_optimize(e);
      }
    }, n, args.repeats);
    (void)u;
    line("LinearDo nx=2 nu=1 nd=2", rf.median_ns, rd.median_ns, hand.median_ns,
         std::max(std::abs(e[0] - fx.disturbance_estimate()(0)), std::abs(e[1] - fx.disturbance_estimate()(1))));
  }

  // ---- FrequencyDob (2.12): orders 2 + 2, 100-sample delay --------------------------------
  {
    const auto gn = dobc::lti::make_tf({-0.2, 1}, {0.5, 1.5, 1}, 0.1);  // (2.12), PROPOSED values
    dobc::FrequencyDob<2, 2> fx(gn, dobc::q_binomial(1, 0.2), Ts);
    dobc::FrequencyDob<> dy(gn, dobc::q_binomial(1, 0.2), Ts);
    auto run = [&](auto& dob) {
      return dobc_bench::measure([&] {
        for (long k = 0; k < n; ++k) {
          dob.step(dob.sample_time(), sin_k[k], cos_k[k]);
          dobc_bench::do_not_optimize(dob.disturbance_estimate());
        }
      }, n, args.repeats);
    };
    const auto rf = run(fx), rd = run(dy);
    auto fo = dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, 1.0 / 6.0);
    const auto ro = run(fo);
    std::printf("%-34s fixed %7.2f  dynamic %7.2f ns/step   dyn/fixed %.2f\n", "FrequencyDob<2,2> (2.12)",
                rf.median_ns, rd.median_ns, rd.median_ns / rf.median_ns);
    std::printf("%-34s %7.2f ns/step\n", "FopdtDob (10.29), Ts = 1/6 min", ro.median_ns);
  }
  return 0;
}
