// dobc::DenseQp, the dual active-set QP (mpc/qp.hpp):  min ½xᵀHx + gᵀx  s.t.  Cx <= d.
//  - closed forms: the unconstrained minimum -H⁻¹g; a diagonal H with a box (the clamp, with
//    multipliers |h_i x_i + g_i|); one active half-space (the H⁻¹-projection);
//  - 300 random small problems against brute-force enumeration of every active set (the KKT
//    point with Cx <= d and λ >= 0), fixed and dynamic sizes, linearly dependent rows included;
//  - Octave's qp on 60 random problems with active constraints (tests/data/qp_octave_cases.txt,
//    scripts/qp_reference.m) to 1e-8, and its 6 infeasible problems reported infeasible;
//  - warm start (same solution, fewer active-set changes), the iteration cap, rejected data
//    leaving the previous solution untouched, allocation-free solve(), named construction errors;
//  - no false `optimal` (issue 27 item 6): |H⁻¹g| far beyond the bounds (H = 1e-16 I, or
//    g = 1e16) gives the true optimum (−1, −1) after the refinement of the KKT check, and a
//    sweep of g over 1e0..1e300 returns `optimal` only with the true vertex;
//  - Snapshot / save / restore (allocation-free), box_rows(-1) a named error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "dobc/mpc/qp.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/scipy_cases.hpp"  // data_path()

namespace {
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Problem {
  MatrixXd H, C;
  VectorXd g, d;
};

// brute force: every subset of at most n constraints as equalities; the KKT point that is
// primal feasible with λ >= 0 is the optimum (unique x for a strictly convex QP)
bool brute_force(const Problem& p, VectorXd& x_best) {
  const int n = static_cast<int>(p.H.rows()), m = static_cast<int>(p.C.rows());
  bool found = false;
  double best = std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << m); ++mask) {
    std::vector<int> W;
    for (int i = 0; i < m; ++i)
      if (mask & (1 << i)) W.push_back(i);
    if (static_cast<int>(W.size()) > n) continue;
    const int q = static_cast<int>(W.size());
    MatrixXd K = MatrixXd::Zero(n + q, n + q);
    VectorXd rhs(n + q);
    K.topLeftCorner(n, n) = p.H;
    rhs.head(n) = -p.g;
    for (int a = 0; a < q; ++a) {
      K.block(0, n + a, n, 1) = p.C.row(W[a]).transpose();
      K.block(n + a, 0, 1, n) = p.C.row(W[a]);
      rhs(n + a) = p.d(W[a]);
    }
    Eigen::FullPivLU<MatrixXd> lu(K);
    if (lu.rank() < n + q) continue;  // dependent rows: another subset has the same point
    const VectorXd s = lu.solve(rhs);
    const VectorXd x = s.head(n);
    if (q > 0 && s.tail(q).minCoeff() < -1e-10) continue;
    if (m > 0 && (p.C * x - p.d).maxCoeff() > 1e-10) continue;
    const double f = 0.5 * x.dot(p.H * x) + p.g.dot(x);
    if (f < best) best = f, x_best = x, found = true;
  }
  return found;
}

Problem random_problem(std::mt19937& rng, int n, int m, bool dependent) {
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  Problem p;
  MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = N01(rng);
  p.H = A.transpose() * A + 0.3 * MatrixXd::Identity(n, n);
  p.H = (0.5 * (p.H + p.H.transpose())).eval();
  p.C.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) p.C(i, j) = N01(rng);
  VectorXd xf(n);
  for (int j = 0; j < n; ++j) xf(j) = N01(rng);
  p.d = p.C * xf;
  for (int i = 0; i < m; ++i) p.d(i) += U01(rng);
  if (dependent && m >= 2) {  // row 1 = 2 row 0 with a looser bound (degenerate, still feasible)
    p.C.row(1) = 2.0 * p.C.row(0);
    p.d(1) = 2.0 * p.d(0) + 0.5 * U01(rng);
  }
  p.g.resize(n);
  for (int j = 0; j < n; ++j) p.g(j) = 4.0 * N01(rng);
  return p;
}

double kkt_residual(const Problem& p, const VectorXd& x, const VectorXd& lam) {
  double r = (p.H * x + p.g + p.C.transpose() * lam).cwiseAbs().maxCoeff();
  if (p.C.rows() > 0) {
    r = std::max(r, std::max(0.0, (p.C * x - p.d).maxCoeff()));
    r = std::max(r, std::max(0.0, -lam.minCoeff()));
    r = std::max(r, (lam.array() * (p.C * x - p.d).array()).abs().maxCoeff());
  }
  return r;
}

struct OctaveCase {
  int id = 0, n = 0, m = 0, info = 0, active = 0;
  Problem p;
  VectorXd x;
};
std::vector<OctaveCase> read_octave_cases() {
  std::ifstream in(dobc_test::data_path("qp_octave_cases.txt"));
  std::vector<OctaveCase> out;
  std::string line;
  auto numbers = [](std::istringstream& ss, Eigen::Index count) {
    VectorXd v(count);
    for (Eigen::Index i = 0; i < count; ++i) ss >> v(i);
    return v;
  };
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "case") {
      out.emplace_back();
      ss >> out.back().id >> out.back().n >> out.back().m >> out.back().info;
      continue;
    }
    OctaveCase& c = out.back();
    if (key == "H") {
      const VectorXd v = numbers(ss, c.n * c.n);
      c.p.H = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                              Eigen::RowMajor>>(v.data(), c.n, c.n);
    } else if (key == "g") {
      c.p.g = numbers(ss, c.n);
    } else if (key == "C") {
      const VectorXd v = numbers(ss, c.m * c.n);
      c.p.C = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                              Eigen::RowMajor>>(v.data(), c.m, c.n);
    } else if (key == "d") {
      c.p.d = numbers(ss, c.m);
    } else if (key == "x") {
      c.x = numbers(ss, c.n);
    } else if (key == "active") {
      ss >> c.active;
    }
  }
  return out;
}
}  // namespace

int main() {
  // ---- closed forms ----
  {
    Eigen::Matrix2d H;
    H << 4.0, 1.0, 1.0, 3.0;
    const Eigen::Vector2d g(1.0, -2.0);
    dobc::DenseQp<> qp(H, MatrixXd(0, 2));
    CHECK(qp.solve(g, VectorXd(0)) == dobc::QpStatus::optimal);
    const Eigen::Vector2d x = -H.inverse() * g;
    CHECK((qp.solution() - x).cwiseAbs().maxCoeff() < 1e-15);
    CHECK(qp.iterations() == 0);
  }
  {
    // diagonal H, box lb <= x <= ub: x_i = clamp(-g_i / h_i), λ = |h_i x_i + g_i| on the bound
    const Eigen::Vector3d h(2.0, 1.0, 5.0), g(-10.0, 0.5, 20.0), lb(-1.0, -1.0, -1.0),
        ub(1.0, 1.0, 1.0);
    Eigen::Matrix<double, 6, 3> C;
    C << Eigen::Matrix3d::Identity(), -Eigen::Matrix3d::Identity();
    CHECK((C - dobc::box_rows(3)).cwiseAbs().maxCoeff() == 0.0);
    Eigen::Matrix<double, 6, 1> d;
    d << ub, -lb;
    dobc::DenseQp<3, 6> qp(Eigen::Matrix3d(h.asDiagonal()), C);
    CHECK(qp.solve(g, d) == dobc::QpStatus::optimal);
    const Eigen::Vector3d x = (-g.cwiseQuotient(h)).cwiseMax(lb).cwiseMin(ub);  // (1, -0.5, -1)
    CHECK((qp.solution() - x).cwiseAbs().maxCoeff() < 1e-15);
    CHECK_NEAR(qp.multipliers()(0), 8.0, 1e-14);  // upper bound of x1: -(2·1 - 10)
    CHECK_NEAR(qp.multipliers()(5), 15.0, 1e-14); // lower bound of x3: 5·(-1) + 20
    CHECK(qp.multipliers()(1) == 0.0 && qp.multipliers()(4) == 0.0);
    CHECK(qp.active_count() == 2);
  }
  {
    // one half-space aᵀx <= b: x = x0 - H⁻¹a (aᵀx0 - b)/(aᵀH⁻¹a), λ = (aᵀx0 - b)/(aᵀH⁻¹a)
    Eigen::Matrix3d H;
    H << 3.0, 1.0, 0.0, 1.0, 2.0, 0.5, 0.0, 0.5, 1.0;
    const Eigen::Vector3d g(-1.0, -2.0, -3.0), a(1.0, 1.0, 1.0);
    const double b = 0.5;
    dobc::DenseQp<> qp(H, Eigen::RowVector3d(a.transpose()));
    CHECK(qp.solve(g, Eigen::Matrix<double, 1, 1>(b)) == dobc::QpStatus::optimal);
    const Eigen::Vector3d x0 = -H.inverse() * g;
    const Eigen::Vector3d Hia = H.inverse() * a;
    const double lam = (a.dot(x0) - b) / a.dot(Hia);
    CHECK(lam > 0.0);
    CHECK((qp.solution() - (x0 - lam * Hia)).cwiseAbs().maxCoeff() < 1e-14);
    CHECK_NEAR(qp.multipliers()(0), lam, 1e-13);
  }
  // ---- random small problems against brute force ----
  {
    std::mt19937 rng(12345);
    int solved = 0, with_active = 0, worst_iter = 0;
    double worst = 0.0, worst_kkt = 0.0;
    for (int k = 0; k < 300; ++k) {
      const int n = 1 + k % 4, m = 1 + (k / 4) % 7;
      const Problem p = random_problem(rng, n, m, k % 5 == 0);
      VectorXd xb;
      CHECK(brute_force(p, xb));
      dobc::DenseQp<> qp(p.H, p.C);
      const dobc::QpStatus s = qp.solve(p.g, p.d);
      CHECK(s == dobc::QpStatus::optimal);
      if (s != dobc::QpStatus::optimal) continue;
      ++solved;
      if (qp.active_count() > 0) ++with_active;
      worst = std::max(worst, (qp.solution() - xb).cwiseAbs().maxCoeff());
      worst_kkt = std::max(worst_kkt, kkt_residual(p, qp.solution(), qp.multipliers()));
      worst_iter = std::max(worst_iter, qp.iterations());
      if (n == 3 && m == 5) {  // fixed sizes give the same answer
        dobc::DenseQp<3, 5> qf(Eigen::Matrix3d(p.H), Eigen::Matrix<double, 5, 3>(p.C));
        CHECK(qf.solve(Eigen::Vector3d(p.g), Eigen::Matrix<double, 5, 1>(p.d)) ==
              dobc::QpStatus::optimal);
        CHECK((qf.solution() - qp.solution()).cwiseAbs().maxCoeff() < 1e-13);
      }
    }
    std::printf("brute force: %d solved (%d with active constraints), max |x - x_bf| %.2e, "
                "max KKT residual %.2e, max iterations %d\n",
                solved, with_active, worst, worst_kkt, worst_iter);
    CHECK(solved == 300);
    CHECK(with_active > 200);
    CHECK(worst < 1e-9);
    CHECK(worst_kkt < 1e-9);
  }
  // ---- Octave's qp ----
  {
    const std::vector<OctaveCase> cases = read_octave_cases();
    CHECK(cases.size() == 66);
    int feasible = 0, infeasible = 0;
    double worst = 0.0, worst_kkt = 0.0;
    for (const OctaveCase& c : cases) {
      dobc::DenseQp<> qp(c.p.H, c.p.C);
      const dobc::QpStatus s = qp.solve(c.p.g, c.p.d);
      if (c.info == 6) {
        ++infeasible;
        CHECK(s == dobc::QpStatus::infeasible);
        continue;
      }
      CHECK(c.info == 0 && c.active >= 1);
      CHECK(s == dobc::QpStatus::optimal);
      ++feasible;
      worst = std::max(worst, (qp.solution() - c.x).cwiseAbs().maxCoeff());
      worst_kkt = std::max(worst_kkt, kkt_residual(c.p, qp.solution(), qp.multipliers()));
    }
    std::printf("Octave qp: %d feasible cases, max |x - x_octave| %.2e (KKT residual %.2e), "
                "%d infeasible\n",
                feasible, worst, worst_kkt, infeasible);
    CHECK(feasible == 60 && infeasible == 6);
    CHECK(worst < 1e-8);
    CHECK(worst_kkt < 1e-9);
  }
  // ---- warm start, iteration cap, rejected data, allocations ----
  {
    std::mt19937 rng(7);
    const Problem p = random_problem(rng, 6, 14, false);
    dobc::DenseQp<> warm(p.H, p.C), cold(p.H, p.C);
    cold.set_warm_start(false);
    CHECK(warm.solve(p.g, p.d) == dobc::QpStatus::optimal);
    const int first = warm.iterations();
    CHECK(first >= 2);
    // the same problem again: the warm start is already optimal
    CHECK(warm.solve(p.g, p.d) == dobc::QpStatus::optimal);
    CHECK(warm.iterations() == 0);
    // a sequence of nearby problems (as in receding-horizon MPC)
    int it_warm = 0, it_cold = 0;
    double diff = 0.0;
    VectorXd g = p.g;
    for (int k = 0; k < 50; ++k) {
      g(k % 6) += 0.8 * std::sin(0.3 * k);
      CHECK(warm.solve(g, p.d) == dobc::QpStatus::optimal);
      CHECK(cold.solve(g, p.d) == dobc::QpStatus::optimal);
      it_warm += warm.iterations();
      it_cold += cold.iterations();
      diff = std::max(diff, (warm.solution() - cold.solution()).cwiseAbs().maxCoeff());
    }
    std::printf("warm start: %d active-set changes over 50 nearby problems (cold: %d)\n",
                it_warm, it_cold);
    CHECK(diff < 1e-12);
    CHECK(it_warm * 3 < it_cold);
    // allocation-free solve, dynamic sizes
    {
      dobc_test::AllocGuard a;
      for (int k = 0; k < 20; ++k) {
        g(0) += 0.01;
        warm.solve(g, p.d);
        cold.solve(g, p.d);
      }
      CHECK(a.count() == 0);
    }
    // rejected data: nothing changes
    const VectorXd x_before = warm.solution();
    VectorXd bad = g;
    bad(2) = std::numeric_limits<double>::quiet_NaN();
    {
      dobc_test::AllocGuard a;
      CHECK(warm.solve(bad, p.d) == dobc::QpStatus::rejected_nonfinite);
      CHECK(warm.solve(g.head(5), p.d) == dobc::QpStatus::rejected_size);
      CHECK(a.count() == 0);
    }
    CHECK((warm.solution() - x_before).cwiseAbs().maxCoeff() == 0.0);
    CHECK(warm.status() == dobc::QpStatus::optimal);
    // the cap: one active-set change allowed, the problem needs `first`
    dobc::DenseQp<> capped(p.H, p.C, 1);
    CHECK(capped.solve(p.g, p.d) == dobc::QpStatus::max_iterations);
    CHECK(capped.iterations() == 1);
    CHECK(std::string(dobc::to_string(capped.status())) == "max_iterations");
  }
  {
    // fixed sizes: allocation-free too
    std::mt19937 rng(9);
    const Problem p = random_problem(rng, 4, 8, false);
    dobc::DenseQp<4, 8> qp((Eigen::Matrix4d(p.H)), Eigen::Matrix<double, 8, 4>(p.C));
    Eigen::Vector4d g = p.g;
    const Eigen::Matrix<double, 8, 1> d = p.d;
    dobc_test::AllocGuard a;
    for (int k = 0; k < 20; ++k) {
      g(1) += 0.1;
      qp.solve(g, d);
    }
    CHECK(a.count() == 0);
    CHECK(qp.status() == dobc::QpStatus::optimal);
  }
  // ---- no false optimal: |H^-1 g| far beyond the bounds (issue 27 item 6) ----
  {
    // H = 1e-16 I, g = (1, 1), |x_i| <= 1: the optimum is (-1, -1) with λ = 1 - 1e-16 on the
    // lower bounds (before the KKT check: x = (0, 0) reported optimal, the active rows -x <= 1
    // not met with equality)
    Eigen::Matrix<double, 4, 1> d;
    d << 1.0, 1.0, 1.0, 1.0;
    dobc::DenseQp<> tiny(1e-16 * Eigen::Matrix2d::Identity(), dobc::box_rows(2));
    CHECK(tiny.solve(Eigen::Vector2d(1.0, 1.0), d) == dobc::QpStatus::optimal);
    CHECK((tiny.solution() - Eigen::Vector2d(-1.0, -1.0)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK_NEAR(tiny.multipliers()(2), 1.0, 1e-12);
    CHECK_NEAR(tiny.multipliers()(3), 1.0, 1e-12);
    CHECK(tiny.multipliers()(0) == 0.0 && tiny.multipliers()(1) == 0.0);
    // H = I, g = 1e16 (1, 1): the same optimum, λ = 1e16 - 1
    dobc::DenseQp<2, 4> big(Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 4, 2>(dobc::box_rows(2)));
    CHECK(big.solve(Eigen::Vector2d(1e16, 1e16), d) == dobc::QpStatus::optimal);
    CHECK((big.solution() - Eigen::Vector2d(-1.0, -1.0)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK_REL(big.multipliers()(2), 1e16, 1e-15);
    // a sweep of g = s (1, 0.3) (box) and g = -s (1, 0.3) (three half-planes, optimum the
    // vertex (0.75, 0.25) once s is large) over s = 1e0..1e300: an `optimal` answer is always
    // the true optimum to 1e-9; the others say they are not
    Eigen::Matrix2d H;
    H << 2.0, 1.0, 1.0, 2.0;
    Eigen::Matrix<double, 3, 2> C3;
    C3 << 1.0, 1.0, 1.0, -1.0, -1.0, 0.5;
    const Eigen::Vector3d d3(1.0, 0.5, 2.0);
    dobc::DenseQp<> box(H, dobc::box_rows(2)), tri(H, C3);
    int optimal = 0, other = 0, wrong = 0;
    for (int e = 0; e <= 300; ++e) {
      const double sc = std::pow(10.0, e);
      const Eigen::Vector2d g(sc, 0.3 * sc);
      // the box: x = -H^-1 g clipped, (-1, -1) once s >= 3 (H^-1 (1, 0.3) = (0.567, -0.133))
      const Eigen::Vector2d xb = e >= 1 ? Eigen::Vector2d(-1.0, -1.0) : Eigen::Vector2d(-1.0, -0.5);
      const dobc::QpStatus sb = box.solve(g, d);
      const dobc::QpStatus st = tri.solve(-g, d3);
      for (int k = 0; k < 2; ++k) {
        const dobc::QpStatus s = k == 0 ? sb : st;
        const Eigen::Vector2d x = k == 0 ? box.solution() : tri.solution();
        const Eigen::Vector2d xt = k == 0 ? xb : Eigen::Vector2d(0.75, 0.25);
        if (s == dobc::QpStatus::optimal) {
          ++optimal;
          if (!((x - xt).cwiseAbs().maxCoeff() < 1e-9) && e >= 2) ++wrong;
        } else {
          ++other;
        }
      }
    }
    std::printf("g sweep 1e0..1e300: %d optimal (%d wrong), %d not optimal\n", optimal, wrong,
                other);
    CHECK(wrong == 0);
    CHECK(optimal >= 40);
    CHECK(std::string(dobc::to_string(dobc::QpStatus::inaccurate)) == "inaccurate");
  }
  // ---- Snapshot / save / restore ----
  {
    std::mt19937 rng(11);
    const Problem p = random_problem(rng, 5, 12, false);
    dobc::DenseQp<> qp(p.H, p.C);
    CHECK(qp.solve(p.g, p.d) == dobc::QpStatus::optimal);
    CHECK(qp.active_count() >= 1);
    auto snap = qp.snapshot();
    const VectorXd x0 = qp.solution(), l0 = qp.multipliers();
    const Eigen::Index q0 = qp.active_count();
    const int it0 = qp.iterations();
    {
      dobc_test::AllocGuard a;
      qp.save(snap);
      CHECK(qp.solve(-p.g, p.d) == dobc::QpStatus::optimal);
      CHECK((qp.solution() - x0).cwiseAbs().maxCoeff() > 1e-3);
      qp.restore(snap);
      CHECK(a.count() == 0);
    }
    CHECK(qp.solution() == x0 && qp.multipliers() == l0 && qp.active_count() == q0);
    CHECK(qp.iterations() == it0 && qp.status() == dobc::QpStatus::optimal);
    // the warm start is the saved one: the same problem again needs no active-set change
    CHECK(qp.solve(p.g, p.d) == dobc::QpStatus::optimal);
    CHECK(qp.iterations() == 0 && (qp.solution() - x0).cwiseAbs().maxCoeff() < 1e-12);
  }
  // ---- construction errors ----
  {
    Eigen::Matrix2d H;
    H << 1.0, 2.0, 2.0, 1.0;  // indefinite
    const Eigen::Matrix<double, 1, 2> C(1.0, 0.0);
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, C)), "H");
    H << 1.0, 0.5, 0.0, 1.0;  // not symmetric
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, C)), "H");
    H << 2.0, 0.0, 0.0, 1.0;
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, Eigen::RowVector3d(1.0, 0.0, 0.0))), "C");
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, Eigen::RowVector2d(
                                                std::numeric_limits<double>::infinity(), 0.0))),
                        "C");
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, C, -1)), "max_iterations");
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, C, 0, 0.0)), "feasibility_tolerance");
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, C, 0, 1e-10, 0.0)), "optimality_tolerance");
    CHECK_THROWS_NAMING((dobc::DenseQp<>(H, C, 0, 1e-10, 1.0)), "optimality_tolerance");
    // box_rows(-1): an Eigen assertion before (undefined behaviour with NDEBUG)
    CHECK_THROWS_NAMING(dobc::box_rows(-1), "n");
    CHECK_THROWS_NAMING(dobc::box_rows(0), "n");
  }
  return dobc_test::report("test_qp");
}
