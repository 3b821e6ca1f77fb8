// TransferFunction and the polynomial helpers (include/dobc/lti/transfer_function.hpp):
// products, sums, derivative, Horner evaluation, roots (companion matrix) and poly-from-roots
// against hand-computed polynomials; the tf degrees/properness, evaluate() with the delay
// against the closed form of the book's (10.29) model, DC gain, series/parallel/feedback
// algebra, inverse, Padé approximants (closed forms and SciPy), and the parameter validation.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>

#include "dobc/lti/transfer_function.hpp"
#include "support/check.hpp"

using namespace dobc::lti;
using cd = std::complex<double>;

namespace {
Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double a : v) x(i++) = a;
  return x;
}
bool equal(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tol = 0.0) {
  return a.size() == b.size() && (a.size() == 0 || (a - b).cwiseAbs().maxCoeff() <= tol);
}
std::vector<double> sorted_real(const Eigen::VectorXcd& r) {
  std::vector<double> v;
  for (Eigen::Index i = 0; i < r.size(); ++i) v.push_back(r(i).real());
  std::sort(v.begin(), v.end());
  return v;
}
}  // namespace

int main() {
  // ---- polynomials ---------------------------------------------------------------------------
  CHECK(equal(poly_multiply(vec({1, 2}), vec({1, 3})), vec({1, 5, 6})));  // (s+2)(s+3)
  CHECK(equal(poly_multiply(vec({2, 0, -1}), vec({3, 1})), vec({6, 2, -3, -1})));
  CHECK(equal(poly_add(vec({1, 2, 3}), vec({1})), vec({1, 2, 4})));
  CHECK(equal(poly_add(vec({1}), vec({1, 2, 3})), vec({1, 2, 4})));
  CHECK(equal(poly_subtract(vec({1, 2}), vec({1, 0})), vec({2})));  // leading zero trimmed
  CHECK(equal(poly_subtract(vec({1, 2}), vec({1, 2})), vec({0})));  // zero polynomial is [0]
  CHECK(equal(poly_derivative(vec({1, 2, 3, 4})), vec({3, 4, 3})));
  CHECK(equal(poly_derivative(vec({5})), vec({0})));
  CHECK(equal(poly_trim(vec({0, 0, 3, 0})), vec({3, 0})));
  CHECK(poly_degree(vec({0, 0, 3, 0})) == 1 && poly_degree(vec({0, 0})) == -1);
  CHECK(poly_eval(vec({1, 0, 1}), 2.0) == 5.0);
  CHECK_NEAR(std::abs(poly_eval(vec({1, 0, 1}), cd(0, 1))), 0.0, 1e-16);  // s^2+1 at j
  CHECK_NEAR(std::abs(poly_eval(vec({1, -2, 3}), cd(1, 1)) - cd(1, 0)), 0.0, 1e-15);
  // (1+j)^2 - 2(1+j) + 3 = 2j - 2 - 2j + 3 = 1

  // roots
  {
    const auto r = sorted_real(poly_roots(vec({1, -6, 11, -6})));  // (s-1)(s-2)(s-3)
    CHECK_NEAR(r[0], 1.0, 1e-13);
    CHECK_NEAR(r[1], 2.0, 1e-13);
    CHECK_NEAR(r[2], 3.0, 1e-13);
    const Eigen::VectorXcd j = poly_roots(vec({1, 0, 1}));  // +-j
    CHECK(j.size() == 2);
    CHECK_NEAR(std::abs(j(0).real()) + std::abs(j(1).real()), 0.0, 1e-15);
    CHECK_NEAR(std::abs(j(0).imag()), 1.0, 1e-15);
    CHECK_NEAR(j(0).imag() + j(1).imag(), 0.0, 1e-15);
    // trailing zeros are exact roots at 0; leading zeros are ignored
    const Eigen::VectorXcd z = poly_roots(vec({0, 1, 2, 0, 0}));
    const auto zr = sorted_real(z);
    CHECK(z.size() == 3 && zr[0] == -2.0 && zr[1] == 0.0 && zr[2] == 0.0);
    CHECK(poly_roots(vec({4})).size() == 0);
    // badly scaled: 1e-3 (s - 1e3)(s - 1e-3) -> balancing keeps both to ~1e-12 relative
    const auto bs = sorted_real(poly_roots(poly_multiply(vec({1e-3, -1}), vec({1, -1e-3}))));
    CHECK_REL(bs[0], 1e-3, 1e-12);
    CHECK_REL(bs[1], 1e3, 1e-12);
    // Wilkinson's polynomial of degree 10 (roots 1..10): numpy.roots gives errors up to 4e-9
    // (NumPy 1.24.2); ours must be at least as good at 1e-8
    Eigen::VectorXd w(10);
    for (int i = 0; i < 10; ++i) w(i) = i + 1;
    const auto wr = sorted_real(poly_roots(poly_from_roots(w)));
    double e = 0.0;
    for (int i = 0; i < 10; ++i) e = std::max(e, std::abs(wr[i] - (i + 1)));
    CHECK_NEAR(e, 0.0, 1e-8);
    CHECK_THROWS_NAMING(poly_roots(vec({0, 0})), "p");
    CHECK_THROWS_NAMING(poly_roots(vec({1, std::nan("")})), "p");
  }
  // poly from roots
  {
    CHECK(equal(poly_from_roots(vec({-1, -2})), vec({1, 3, 2})));
    Eigen::VectorXcd c(2);
    c << cd(-1, 2), cd(-1, -2);  // (s+1)^2 + 4
    CHECK(equal(poly_from_roots(c), vec({1, 2, 5}), 1e-15));
    CHECK(equal(poly_from_roots(Eigen::VectorXd(0)), vec({1})));
    Eigen::VectorXcd bad(1);
    bad << cd(0, 1);
    CHECK_THROWS_NAMING(poly_from_roots(bad), "roots");
    // round trip through the roots of a random-looking polynomial
    const Eigen::VectorXd p = vec({1, 0.3, -2.2, 1.7, 0.9});
    CHECK(equal(poly_from_roots(poly_roots(p)), p, 1e-13));
  }

  // ---- transfer functions: construction and degrees -----------------------------------------
  {
    const auto g = make_tf({0, 0, 2}, {1, 3, 2});
    CHECK(equal(g.num, vec({2})));  // leading zeros trimmed
    CHECK(g.num_degree() == 0 && g.den_degree() == 2 && g.relative_degree() == 2);
    CHECK(g.is_proper() && g.is_strictly_proper());
    const auto p = make_tf({1, 1}, {2, 1});
    CHECK(p.relative_degree() == 0 && p.is_proper() && !p.is_strictly_proper());
    const auto im = make_tf({1, 0, 0}, {1, 1});
    CHECK(im.relative_degree() == -1 && !im.is_proper());
    const auto z = make_tf({0}, {1, 1});
    CHECK(z.is_zero() && z.num_degree() == -1 && z.relative_degree() == 2 && z.is_strictly_proper());
    const TransferFunction one;
    CHECK(one.evaluate(cd(0.3, 2.0)) == cd(1.0, 0.0));
  }
  // ---- evaluate with a delay: book (10.29) Gn = 9.98 e^{-1.8 s}/(11.965 s + 1) ---------------
  // closed form at s = j w: |G| = 9.98/sqrt(1 + (11.965 w)^2), arg G = -atan(11.965 w) - 1.8 w
  {
    const auto gn = make_tf({9.98}, {11.965, 1}, 1.8);
    for (double w : {0.01, 0.1, 1.0, 3.0}) {
      const cd g = gn.evaluate(cd(0, w));
      CHECK_REL(std::abs(g), 9.98 / std::sqrt(1 + std::pow(11.965 * w, 2)), 1e-14);
      const double ph = -std::atan(11.965 * w) - 1.8 * w;
      CHECK_NEAR(std::abs(g / std::abs(g) - std::polar(1.0, ph)), 0.0, 1e-14);
    }
    CHECK_NEAR(gn.dc_gain(), 9.98, 1e-15);
    // at a real s: 9.98 e^{-1.8}/(11.965 + 1)
    CHECK_REL(gn.evaluate(cd(1, 0)).real(), 9.98 * std::exp(-1.8) / 12.965, 1e-15);
    CHECK(gn.rational_part().delay == 0.0 && gn.delay == 1.8);
    // (s+2)/(s^2+3s+2) = 1/(s+1): 0.5 at s = 1
    CHECK_NEAR(make_tf({1, 2}, {1, 3, 2}).evaluate(cd(1, 0)).real(), 0.5, 1e-16);
    CHECK_THROWS_NAMING(make_tf({1}, {1, 0}).dc_gain(), "den");  // integrator
  }
  // ---- poles, zeros, normalisation ----------------------------------------------------------
  {
    const auto g = make_tf({2, 6}, {2, 5, 2});  // 2(s+3)/(2(s+2)(s+0.5))
    const auto p = sorted_real(g.poles());
    CHECK_NEAR(p[0], -2.0, 1e-15);
    CHECK_NEAR(p[1], -0.5, 1e-15);
    CHECK_NEAR(g.zeros()(0).real(), -3.0, 1e-15);
    CHECK(make_tf({3}, {1, 1}).zeros().size() == 0);
    const auto n = g.normalized();
    CHECK(equal(n.num, vec({1, 3})) && equal(n.den, vec({1, 2.5, 1})));
  }
  // ---- algebra -----------------------------------------------------------------------------
  {
    const auto a = make_tf({1}, {1, 1}, 0.5), b = make_tf({2}, {1, 3}, 1.3);
    const auto ab = a * b;  // 2/(s^2+4s+3), delay 1.8
    CHECK(equal(ab.num, vec({2})) && equal(ab.den, vec({1, 4, 3})));
    CHECK_NEAR(ab.delay, 1.8, 1e-15);
    const cd s(0.7, 0.3);
    CHECK_NEAR(std::abs(ab.evaluate(s) - a.evaluate(s) * b.evaluate(s)), 0.0, 1e-15);
    CHECK(equal((3.0 * a).num, vec({3})) && equal((a * 3.0).num, vec({3})));
    // parallel: 1/(s+1) + 1/(s+2) = (2s+3)/(s^2+3s+2)
    const auto sum = make_tf({1}, {1, 1}) + make_tf({1}, {1, 2});
    CHECK(equal(sum.num, vec({2, 3})) && equal(sum.den, vec({1, 3, 2})));
    CHECK_THROWS_NAMING(a + b, "delay");  // different delays
    const auto same = a + make_tf({1}, {1, 2}, 0.5);
    CHECK(same.delay == 0.5);
    // 1 - Q for the book's Q = 1/(lambda s + 1): lambda s/(lambda s + 1)
    for (double lam : {2.0, 0.2, 0.02}) {
      const auto q = make_tf({1}, {lam, 1});
      const auto s1 = 1.0 - q;
      CHECK(equal(s1.num, vec({lam, 0})) && equal(s1.den, vec({lam, 1})));
      CHECK(equal((q - 1.0).num, vec({-lam, 0})));
      CHECK(equal((q + 1.0).num, vec({lam, 2})));
    }
    const auto neg = -a;
    CHECK(equal(neg.num, vec({-1})) && neg.delay == 0.5);
    CHECK(equal((a - a).num, vec({0})));
    // zero plus a delayed tf is that tf
    CHECK((make_tf({0}, {1}) + b).delay == 1.3);
  }
  // ---- inverse -------------------------------------------------------------------------------
  {
    const auto g = make_tf({2}, {1, 3});
    const auto gi = g.inverse();  // (s+3)/2
    CHECK(equal(gi.num, vec({1, 3})) && equal(gi.den, vec({2})));
    CHECK(gi.relative_degree() == -1);
    const cd s(0.2, -1.1);
    CHECK_NEAR(std::abs(gi.evaluate(s) * g.evaluate(s) - 1.0), 0.0, 1e-15);
    CHECK_THROWS_NAMING(make_tf({1}, {1, 1}, 0.1).inverse(), "delay");
    CHECK_THROWS_NAMING(make_tf({0}, {1, 1}).inverse(), "num");
    // the book's DOB uses Q Gn^{-1} with the rational part of a delayed Gn
    const auto gn = make_tf({9.98}, {11.965, 1}, 1.8);
    const auto qgi = make_tf({1}, {0.3, 1}) * gn.rational_part().inverse();
    CHECK(qgi.relative_degree() == 0 && qgi.delay == 0.0);
    CHECK_NEAR(qgi.dc_gain(), 1.0 / 9.98, 1e-16);
  }
  // ---- feedback ----------------------------------------------------------------------------
  {
    const auto t = feedback(make_tf({1}, {1, 0}), make_tf({1}, {1}));  // 1/s, unity: 1/(s+1)
    CHECK(equal(t.num, vec({1})) && equal(t.den, vec({1, 1})));
    const auto t2 = feedback(make_tf({2}, {1, 1, 0}), TransferFunction());  // 2/(s^2+s+2)
    CHECK(equal(t2.den, vec({1, 1, 2})));
    const auto tp = feedback(make_tf({1}, {1, 1}), make_tf({0.5}, {1}), +1);  // 1/(s+0.5)
    CHECK(equal(tp.num, vec({1})) && equal(tp.den, vec({1, 0.5})));
    const cd s(0.4, 0.9);  // T = G/(1 + G H) at a point
    const auto g = make_tf({1, 2}, {1, 2, 3}), h = make_tf({4}, {1, 5});
    CHECK_NEAR(std::abs(feedback(g, h).evaluate(s) -
                        g.evaluate(s) / (1.0 + g.evaluate(s) * h.evaluate(s))), 0.0, 1e-15);
    CHECK_THROWS_NAMING(feedback(g, h, 0), "sign");
    CHECK_THROWS_NAMING(feedback(make_tf({1}, {1, 1}, 0.2), h), "delay");
    CHECK_THROWS_NAMING(feedback(make_tf({-1}, {1}), TransferFunction()), "den");  // 1 + G = 0
  }
  // ---- Padé approximation of a delay -----------------------------------------------------------
  {
    const double th = 1.8;  // the book's (10.29) dead time
    const auto p1 = pade(th, 1);
    CHECK(equal(p1.num, vec({-0.9, 1}), 1e-16) && equal(p1.den, vec({0.9, 1}), 1e-16));
    const auto p2 = pade(th, 2);  // (1 - th s/2 + th^2 s^2/12)/(1 + th s/2 + th^2 s^2/12)
    CHECK(equal(p2.num, vec({th * th / 12, -th / 2, 1}), 1e-15));
    CHECK(equal(p2.den, vec({th * th / 12, th / 2, 1}), 1e-15));
    // orders 3 and 4 against scipy.interpolate.pade(Taylor coefficients of e^{-1.8 s}, n, n)
    // (SciPy 1.10.1; solved numerically there, so agreement to ~1e-13 only):
    //   n = 3: num [-0.0486, 0.324, -0.9, 1], den [0.0486, 0.324, 0.9, 1]
    //   n = 4: den [0.0062485714285726588, 0.069428571428580665, 0.34714285714288512, 0.9, 1]
    const auto p3 = pade(th, 3), p4 = pade(th, 4);
    CHECK(equal(p3.num, vec({-0.0486, 0.324, -0.9, 1}), 1e-12));
    CHECK(equal(p3.den, vec({0.0486, 0.324, 0.9, 1}), 1e-12));
    CHECK(equal(p4.den, vec({0.0062485714285726588, 0.069428571428580665, 0.34714285714288512, 0.9, 1}),
                1e-12));
    CHECK_REL(p4.den(0), std::pow(th, 4) / 1680.0, 1e-15);  // c_4 = 4! 4!/8! = 1/1680
    for (int n = 1; n <= 6; ++n) {
      const auto p = pade(th, n);
      double emag = 0.0;
      for (double x : {0.01, 0.3, 1.0, 10.0, 100.0})
        emag = std::max(emag, std::abs(std::abs(p.evaluate(cd(0, x))) - 1.0));
      CHECK_NEAR(emag, 0.0, 1e-13);  // all-pass
      CHECK(p.delay == 0.0 && p.dc_gain() == 1.0);
      // low-frequency phase error O((th w)^{2n+1}): at th w = 0.18 it is below 0.18^{2n+1}
      const double w = 0.1;
      const double err = std::abs(std::arg(p.evaluate(cd(0, w)) * std::polar(1.0, th * w)));
      CHECK(err < std::pow(th * w, 2 * n + 1));
      // stable: every pole in the open left half plane
      CHECK(p.poles().real().maxCoeff() < 0.0);
    }
    CHECK(pade(0.0, 3).evaluate(cd(0.3, 1.0)) == cd(1.0, 0.0));
    CHECK_THROWS_NAMING(pade(-1.0, 2), "theta");
    CHECK_THROWS_NAMING(pade(1.0, 0), "order");
    CHECK_THROWS_NAMING(pade(1.0, 11), "order");
  }

  // ---- validation ----------------------------------------------------------------------------
  {
    CHECK_THROWS_NAMING(make_tf({1}, {0, 1}), "den");
    CHECK_THROWS_NAMING(make_tf({1}, {}), "den");
    CHECK_THROWS_NAMING(make_tf({}, {1}), "num");
    CHECK_THROWS_NAMING(make_tf({1}, {1, 1}, -0.1), "delay");
    CHECK_THROWS_NAMING(make_tf({1}, {1, 1}, INFINITY), "delay");
    CHECK_THROWS_NAMING(make_tf({1}, {1, 1}, std::nan("")), "delay");
    CHECK_THROWS_NAMING(make_tf({std::nan("")}, {1, 1}), "num");
    CHECK_THROWS_NAMING(make_tf({1}, {1, INFINITY}), "den");
    CHECK_THROWS_NAMING(TransferFunction(vec({1}), Eigen::VectorXd(0)), "den");
    CHECK_THROWS_NAMING(std::nan("") * make_tf({1}, {1, 1}), "k");
    TransferFunction g = make_tf({1}, {1, 1});
    g.delay = -1.0;
    CHECK_THROWS_NAMING(g.validate(), "delay");
  }
  return dobc_test::report("test_lti_transfer_function");
}
