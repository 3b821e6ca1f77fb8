// µs per DMC update() and per QP solve for the 2 x 2 ball-mill problem of Chapter 11 (the
// book's G11, G21, G22 and the PROPOSED G12 of docs/parameters.md; Ts = 0.5 min, model horizon
// N = 120, P = 20, M = 2, We = I, Wu = 0.1 I), beside hand-written equivalents in the same
// binary (docs/benchmarks.md keeps the table):
//  - unconstrained: dobc::Dmc::update beside a hand-written DMC step in plain loops (the same
//    free-response matrix and gain, computed once outside the timed region); a consistency line
//    prints the largest difference of the two commands;
//  - constrained (u1 in [60, 70], u2 in [40, 50], |du| <= 0.5, y1 in [68, 72], y2 in [140, 170],
//    in deviation from the operating point u = (65, 45), y = (70, 150)): Dmc::update with the
//    constraints active at most samples, and the QP of one such sample solved on its own, cold
//    and warm-started. `--dump-octave FILE` writes that QP for scripts/bench_qp_octave.m, which
//    times Octave's qp on the same problem (the ratio is reported in docs/benchmarks.md).
//
// Usage: bench_mpc [--repeats N] [--scale S] [--dump-octave FILE]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/lti/step_response.hpp"
#include "dobc/mpc/dmc.hpp"
#include "dobc/mpc/qp.hpp"

namespace {
using V2 = Eigen::Vector2d;
using dobc::lti::make_tf;

dobc::lti::StepResponseModel ball_mill_model() {
  using Row = std::vector<dobc::lti::TransferFunction>;
  return dobc::lti::step_response_model(
      std::vector<Row>{{make_tf({-0.58}, {2.5, 1.0}, 0.68), make_tf({0.26}, {3.0, 1.0}, 1.5)},
       {make_tf({2.2}, {6.0, 1.0}, 0.6), make_tf({2.83}, {3.5, 1.0}, 0.13)}},
      0.5, 120);
}

dobc::DmcSettings settings(bool constrained) {
  dobc::DmcSettings s;
  s.P = 20;
  s.M = 2;
  s.We = Eigen::Matrix2d::Identity();
  s.Wu = 0.1 * Eigen::Matrix2d::Identity();
  if (constrained) {
    s.u_min = V2(-5.0, -5.0);
    s.u_max = V2(5.0, 5.0);
    s.du_max = V2(0.5, 0.5);
    s.y_min = V2(-2.0, -10.0);
    s.y_max = V2(2.0, 20.0);
  }
  return s;
}

// set-points that drive the inputs to their limits, and a first-order "process" toward the
// model's steady state (cheap next to the controller)
V2 setpoint(long k) { return (k / 40) % 2 == 0 ? V2(1.8, 15.0) : V2(-1.5, -8.0); }

void write_octave(const char* path, const dobc::DenseQp<>& qp, const Eigen::VectorXd& g,
                  const Eigen::VectorXd& d) {
  std::FILE* f = std::fopen(path, "w");
  if (!f) return;
  auto mat = [&](const char* name, const Eigen::MatrixXd& M) {
    std::fprintf(f, "%s = [", name);
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      for (Eigen::Index j = 0; j < M.cols(); ++j) std::fprintf(f, " %.17g", M(i, j));
      std::fprintf(f, ";");
    }
    std::fprintf(f, "];\n");
  };
  mat("H", qp.hessian());
  mat("g", g);
  mat("C", qp.constraint_matrix());
  mat("d", d);
  std::fclose(f);
}
}  // namespace

int main(int argc, char** argv) {
  dobc_bench::Args args(argc, argv);
  const char* dump = nullptr;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--dump-octave") == 0) dump = argv[i + 1];
  const auto model = ball_mill_model();
  const Eigen::Matrix2d G0 = model.at(1000);
  const long n = static_cast<long>(2000 * args.scale);

  // ---- unconstrained: dobc vs hand-written ----
  {
    dobc::Dmc<2, 2> dmc(model, settings(false));
    const Eigen::MatrixXd F = dmc.free_response_matrix(), K = dmc.unconstrained_gain();
    const int P = 20;
    const Eigen::Index np = F.cols();
    std::vector<double> past(static_cast<std::size_t>(np)), yf(static_cast<std::size_t>(2 * P)),
        e(static_cast<std::size_t>(2 * P));
    double diff = 0.0;
    auto run_dobc = [&](bool check) {
      V2 u = V2::Zero(), y = V2::Zero();
      dmc.start(0.0, u);
      std::fill(past.begin(), past.end(), 0.0);
      double uh[2] = {0.0, 0.0};
      for (long k = 0; k < n; ++k) {
        const V2 r = setpoint(k);
        const V2 cmd = dmc.update(0.5 * k, k == 0 ? 0.0 : 0.5, y, r, u);
        if (check) {  // the hand-written step on the same data
          if (k > 0) {
            for (Eigen::Index i = np - 1; i >= 2; --i) past[i] = past[i - 2];
            past[0] = u(0) - uh[0];
            past[1] = u(1) - uh[1];
          }
          uh[0] = u(0);
          uh[1] = u(1);
          for (int i = 0; i < 2 * P; ++i) {
            double s = y(i % 2);
            for (Eigen::Index j = 0; j < np; ++j) s += F(i, j) * past[j];
            e[i] = s - r(i % 2);
          }
          for (int c = 0; c < 2; ++c) {
            double du = 0.0;
            for (int i = 0; i < 2 * P; ++i) du -= K(c, i) * e[i];
            diff = std::max(diff, std::abs(u(c) + du - cmd(c)));
          }
        }
        u = cmd;
        y += 0.2 * (G0 * u - y);
      }
      dobc_bench::do_not_optimize(u);
    };
    auto run_hand = [&] {
      double u[2] = {0.0, 0.0}, uh[2] = {0.0, 0.0}, y[2] = {0.0, 0.0};
      std::fill(past.begin(), past.end(), 0.0);
      for (long k = 0; k < n; ++k) {
        const V2 r = setpoint(k);
        if (k > 0) {
          for (Eigen::Index i = np - 1; i >= 2; --i) past[i] = past[i - 2];
          past[0] = u[0] - uh[0];
          past[1] = u[1] - uh[1];
        }
        uh[0] = u[0];
        uh[1] = u[1];
        for (int i = 0; i < 2 * P; ++i) {
          double s = y[i % 2];
          for (Eigen::Index j = 0; j < np; ++j) s += F(i, j) * past[j];
          e[i] = s - r(i % 2);
        }
        for (int c = 0; c < 2; ++c) {
          double du = 0.0;
          for (int i = 0; i < 2 * P; ++i) du -= K(c, i) * e[i];
          u[c] += du;
        }
        const double y0 = y[0], y1 = y[1];
        y[0] += 0.2 * (G0(0, 0) * u[0] + G0(0, 1) * u[1] - y0);
        y[1] += 0.2 * (G0(1, 0) * u[0] + G0(1, 1) * u[1] - y1);
      }
      dobc_bench::do_not_optimize(u);
    };
    run_dobc(true);
    const auto a = dobc_bench::measure([&] { run_dobc(false); }, n, args.repeats);
    const auto b = dobc_bench::measure(run_hand, n, args.repeats);
    dobc_bench::print("Dmc<2,2>::update, unconstrained (P=20, M=2, N=120)", a, "step");
    dobc_bench::print("hand-written DMC step, unconstrained", b, "step");
    std::printf("ratio dobc / hand-written: %.2f (commands agree to %.1e)\n",
                a.median_ns / b.median_ns, diff);
  }
  // ---- constrained ----
  {
    dobc::Dmc<2, 2> dmc(model, settings(true));
    long active = 0;
    Eigen::VectorXd g_keep, d_keep;
    auto run = [&](bool record) {
      V2 u = V2::Zero(), y = V2::Zero();
      dmc.start(0.0, u);
      for (long k = 0; k < n; ++k) {
        const V2 cmd = dmc.update(0.5 * k, k == 0 ? 0.0 : 0.5, y, setpoint(k), u);
        if (record && dmc.qp() && dmc.qp()->active_count() > 0) {
          ++active;
          if (g_keep.size() == 0 && dmc.qp()->active_count() >= 2) {
            g_keep = dmc.qp_linear_term();
            d_keep = dmc.qp_bounds();
          }
        }
        u = cmd;
        y += 0.2 * (G0 * u - y);
      }
      dobc_bench::do_not_optimize(u);
    };
    run(true);
    const auto a = dobc_bench::measure([&] { run(false); }, n, args.repeats);
    dobc_bench::print("Dmc<2,2>::update, constrained", a, "step");
    std::printf("constraint rows: %ld (16 on the inputs, 80 on the outputs)\n",
                static_cast<long>(dmc.constraint_rows()));
    std::printf("constraints active at %ld of %ld samples; fallbacks %ld, holds %ld\n", active, n,
                dmc.fallbacks(), dmc.holds());
    if (g_keep.size() > 0) {
      dobc::DenseQp<> cold(dmc.qp()->hessian(), dmc.qp()->constraint_matrix());
      cold.set_warm_start(false);
      dobc::DenseQp<> warm = cold;
      warm.set_warm_start(true);
      warm.solve(g_keep, d_keep);
      const long m = static_cast<long>(20000 * args.scale);
      const auto c = dobc_bench::measure(
          [&] {
            for (long k = 0; k < m; ++k) cold.solve(g_keep, d_keep);
          },
          m, args.repeats);
      const auto w = dobc_bench::measure(
          [&] {
            for (long k = 0; k < m; ++k) warm.solve(g_keep, d_keep);
          },
          m, args.repeats);
      dobc_bench::print("DenseQp::solve of one sample's QP, cold", c, "solve");
      dobc_bench::print("DenseQp::solve of the same QP, warm-started", w, "solve");
      std::printf("that QP: %ld variables, %ld rows, %ld active, %d active-set changes cold\n",
                  static_cast<long>(cold.variables()), static_cast<long>(cold.constraints()),
                  static_cast<long>(cold.active_count()), cold.iterations());
      if (dump) {
        write_octave(dump, cold, g_keep, d_keep);
        std::printf("wrote %s (time Octave's qp on it: octave --no-gui -q "
                    "scripts/bench_qp_octave.m %s)\n",
                    dump, dump);
      }
    }
  }
  return 0;
}
