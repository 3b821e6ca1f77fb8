// µs per DMC update() and per QP solve for the 2 x 2 ball-mill problem of Chapter 11 (the
// book's G11, G21, G22 and the PROPOSED G12 of docs/parameters.md; Ts = 0.5 min, model horizon
// N = 120, P = 20, M = 2, We = I, Wu = 0.1 I), beside hand-written equivalents in the same
// binary (docs/benchmarks.md keeps the table):
//  - unconstrained: dobc::Dmc::update beside a hand-written DMC step in plain loops (the same
//    free-response matrix and gain, computed once outside the timed region); a consistency line
//    prints the largest difference of the two commands;
//  - unconstrained with the gain folded into the free response (DmcSettings::fold_gain:
//    du = K_r (r - y) - (K F) dU_past) beside a hand-written folded DMC (HandFoldedDmc: the same
//    K F and K_r, the move history in a mirrored ring buffer so that the window is one
//    contiguous vector and a sample shifts nothing, the two dot products by Eigen), each one
//    step per call through a function that is not inlined; the commands of the folded Dmc, the
//    hand-written one and the default Dmc are compared (to 1e-12 relative: the sums are taken
//    in other orders) and the binary exits with status 1 if they are not;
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
#include <algorithm>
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

// The hand-written DMC with the gain folded into the free-response update: du = K_r (r - y) -
// KF h, h the past moves (newest first) in a mirrored ring buffer: entry i lives at pos + i and
// pos + i + np, so the window [pos, pos + np) is contiguous and pushing a move moves pos only.
// A non-finite y, r, applied input or command holds the command.
struct HandFoldedDmc {
  Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor> KF;
  Eigen::Matrix2d Kr;
  std::vector<double> ring;
  Eigen::Index np = 0, pos = 0;
  V2 u = V2::Zero(), u_last = V2::Zero();
  bool first = true;
  void start(const V2& u0) {
    std::fill(ring.begin(), ring.end(), 0.0);
    pos = 0;
    u = u_last = u0;
    first = true;
  }
  const V2& update(const V2& y, const V2& r, const V2& ua) {
    if (!y.allFinite() || !r.allFinite() || !ua.allFinite()) return u;
    if (!first) {  // push the move of the last interval
      pos = pos >= 2 ? pos - 2 : np - 2;
      ring[static_cast<std::size_t>(pos)] = ring[static_cast<std::size_t>(pos + np)] = ua(0) - u_last(0);
      ring[static_cast<std::size_t>(pos + 1)] = ring[static_cast<std::size_t>(pos + np + 1)] = ua(1) - u_last(1);
      u_last = ua;
    }
    const Eigen::Map<const Eigen::VectorXd> h(ring.data() + pos, np);
    const V2 e = r - y;
    const V2 c(ua(0) + (Kr.row(0).dot(e) - KF.row(0).dot(h)), ua(1) + (Kr.row(1).dot(e) - KF.row(1).dot(h)));
    if (!c.allFinite()) return u;
    first = false;
    u = c;
    return u;
  }
};
// one DMC step per call, for the timings and for benchmarks/count_instructions.sh (noipa: not
// inlined, and the two dobc ones, whose code is the same, not merged into one function)
__attribute__((noipa)) V2 dmc_step_folded(dobc::Dmc<2, 2>& dmc, long k, const V2& y, const V2& r,
                                             const V2& u) {
  return dmc.update(0.5 * static_cast<double>(k), k == 0 ? 0.0 : 0.5, y, r, u);
}
__attribute__((noipa)) V2 dmc_step_default(dobc::Dmc<2, 2>& dmc, long k, const V2& y, const V2& r,
                                              const V2& u) {
  return dmc.update(0.5 * static_cast<double>(k), k == 0 ? 0.0 : 0.5, y, r, u);
}
__attribute__((noipa)) V2 hand_dmc_step(HandFoldedDmc& h, const V2& y, const V2& r, const V2& u) {
  return h.update(y, r, u);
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
  // ---- unconstrained, folded gain: dobc (fold_gain) vs hand-written folded vs dobc default ----
  {
    dobc::DmcSettings sf = settings(false);
    sf.fold_gain = true;
    dobc::Dmc<2, 2> fold(model, sf), plain(model, settings(false));
    if (!fold.folded()) {
      std::printf("Dmc with fold_gain does not report folded()\n");
      return 1;
    }
    HandFoldedDmc hand;
    hand.np = plain.free_response_matrix().cols();
    hand.KF = plain.unconstrained_gain() * plain.free_response_matrix();
    hand.Kr.setZero();
    for (int i = 0; i < 20; ++i) hand.Kr += plain.unconstrained_gain().middleCols(2 * i, 2);
    hand.ring.assign(static_cast<std::size_t>(2 * hand.np), 0.0);
    // the check: the three on the closed loop of the default Dmc
    {
      V2 u = V2::Zero(), y = V2::Zero();
      fold.start(0.0, u);
      plain.start(0.0, u);
      hand.start(u);
      double worst_fold = 0.0, worst_hand = 0.0, scale = 0.0;
      for (long k = 0; k < n; ++k) {
        const V2 r = setpoint(k);
        const V2 c = dmc_step_default(plain, k, y, r, u), cf = dmc_step_folded(fold, k, y, r, u),
                 ch = hand_dmc_step(hand, y, r, u);
        scale = std::max(scale, (c - u).cwiseAbs().maxCoeff());
        worst_fold = std::max(worst_fold, (cf - c).cwiseAbs().maxCoeff());
        worst_hand = std::max(worst_hand, (ch - cf).cwiseAbs().maxCoeff());
        u = c;
        y += 0.2 * (G0 * u - y);
      }
      const double yf_diff = (fold.free_response() - plain.free_response()).cwiseAbs().maxCoeff();
      std::printf("folded Dmc - default Dmc: commands %.1e, free_response() %.1e; hand-written - "
                  "folded Dmc: %.1e (largest move %.3g)\n",
                  worst_fold, yf_diff, worst_hand, scale);
      if (!(worst_fold <= 1e-12 * std::max(1.0, scale) && worst_hand <= 1e-12 * std::max(1.0, scale) &&
            yf_diff <= 1e-10 * std::max(1.0, plain.free_response().cwiseAbs().maxCoeff()))) {
        std::printf("the folded DMCs do not agree with the default one\n");
        return 1;
      }
    }
    auto run = [&](auto step) {
      V2 u = V2::Zero(), y = V2::Zero();
      step(-1, y, y, u);  // start
      for (long k = 0; k < n; ++k) {
        u = step(k, y, setpoint(k), u);
        y += 0.2 * (G0 * u - y);
      }
      dobc_bench::do_not_optimize(u);
    };
    auto on_fold = [&](long k, const V2& y, const V2& r, const V2& u) -> V2 {
      if (k < 0) { fold.start(0.0, u); return u; }
      return dmc_step_folded(fold, k, y, r, u);
    };
    auto on_plain = [&](long k, const V2& y, const V2& r, const V2& u) -> V2 {
      if (k < 0) { plain.start(0.0, u); return u; }
      return dmc_step_default(plain, k, y, r, u);
    };
    auto on_hand = [&](long k, const V2& y, const V2& r, const V2& u) -> V2 {
      if (k < 0) { hand.start(u); return u; }
      return hand_dmc_step(hand, y, r, u);
    };
    const auto a = dobc_bench::measure([&] { run(on_fold); }, n, args.repeats);
    const auto b = dobc_bench::measure([&] { run(on_hand); }, n, args.repeats);
    const auto c = dobc_bench::measure([&] { run(on_plain); }, n, args.repeats);
    dobc_bench::print("Dmc<2,2>::update, fold_gain, one call per step", a, "step");
    dobc_bench::print("hand-written folded DMC, one call per step", b, "step");
    dobc_bench::print("Dmc<2,2>::update, default, one call per step", c, "step");
    std::printf("ratio dobc (fold_gain) / hand-written folded: %.2f (medians), %.2f (minima); "
                "dobc default / hand-written folded: %.2f (medians)\n",
                a.median_ns / b.median_ns, a.min_ns / b.min_ns, c.median_ns / b.median_ns);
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
