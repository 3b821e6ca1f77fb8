// The construction-time message formatter (core/format.hpp, issue 29) and the scalar checks of
// core/validate.hpp: validate::Message writes every number as a default-formatted
// std::ostringstream does (the reference here, the C locale), so the messages read as before;
// all_finite / finite / positive / nonnegative test a float in float, a double in double.
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"
#include "support/check.hpp"

namespace {
template <class T>
std::string by_stream(const T& v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
template <class T>
std::string by_message(const T& v) {
  dobc::validate::Message m;
  m << v;
  return m.str();
}
int mismatches = 0;
template <class T>
void same(const T& v) {
  const std::string a = by_message(v), b = by_stream(v);
  if (a != b) {
    if (++mismatches <= 10) std::printf("  Message '%s' != ostringstream '%s'\n", a.c_str(), b.c_str());
  }
  CHECK(a == b);
}
}  // namespace

int main() {
  using dobc::validate::Message;
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // 1. numbers as std::ostream writes them
  for (double v : {0.0, -0.0, 1.0, -0.1, 0.5, 1e-3, 1e-5, 1e-4, 123456.0, 1234567.0, 1e10, 1e-12,
                   -2.5e-300, 1.7976931348623157e308, 4.9e-324, 6.4e4, 0.30000000000000004,
                   999999.5, 9.9999949999e-5, inf, -inf, nan, -nan})
    same(v);
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> mant(-10.0, 10.0);
  std::uniform_int_distribution<int> expo(-320, 308);
  for (int k = 0; k < 20000; ++k) {
    const double v = mant(rng) * std::pow(10.0, expo(rng));
    same(v);
    same(static_cast<float>(v));
  }
  for (long long v : {0LL, 1LL, -1LL, 42LL, -1234567890123LL,
                      std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max()})
    same(v);
  same(static_cast<Eigen::Index>(-7));
  same(3);
  same(-3);
  same(7u);
  same(static_cast<std::size_t>(18446744073709551615ULL));
  same(static_cast<short>(-12));
  same(true);
  same(false);
  same('x');
  same(std::complex<double>(-1.5, 2e-7));
  same(std::complex<double>(0.0, -inf));
  same(std::string("text"));
  CHECK(mismatches == 0);

  // a whole message, text and numbers mixed, against the stream
  {
    std::ostringstream os;
    Message m;
    os << "must be " << 3 << "x" << Eigen::Index(2) << " (got " << -0.1 << ", " << 1e-13
       << std::string(" and ") << std::complex<double>(1, -1) << ')';
    m << "must be " << 3 << "x" << Eigen::Index(2) << " (got " << -0.1 << ", " << 1e-13
      << std::string(" and ") << std::complex<double>(1, -1) << ')';
    CHECK(m.str() == os.str());
    CHECK(m.str() == "must be 3x2 (got -0.1, 1e-13 and (1,-1))");
  }

  // 2. the messages of core/validate.hpp, unchanged
  CHECK_THROWS_NAMING(dobc::validate::positive(-0.1, "dt"), "dobc: dt: must be finite and > 0 (got -0.1)");
  CHECK_THROWS_NAMING(dobc::validate::positive(-1.0f, "omega_o"),
                      "dobc: omega_o: must be finite and > 0 (got -1)");
  CHECK_THROWS_NAMING(dobc::validate::positive(nan, "Ts"), "dobc: Ts: must be finite and > 0 (got nan)");
  CHECK_THROWS_NAMING(dobc::validate::nonnegative(-inf, "theta"),
                      "dobc: theta: must be finite and >= 0 (got -inf)");
  CHECK_THROWS_NAMING(dobc::validate::nonnegative(-2, "N"), "dobc: N: must be finite and >= 0 (got -2)");
  CHECK_THROWS_NAMING(dobc::validate::square(Eigen::MatrixXd::Zero(2, 3), "A"),
                      "dobc: A: must be square (got 2x3)");
  CHECK_THROWS_NAMING(dobc::validate::hurwitz(Eigen::Matrix2d::Identity(), "L", "-L*Bd"),
                      "dobc: L: -L*Bd is not Hurwitz (largest real part of its eigenvalues = 1)");
  CHECK_THROWS_NAMING(dobc::validate::finite(Eigen::Vector3f(1.0f, nan, 0.0f), std::string("y")),
                      "dobc: y: must be finite (contains NaN or Inf)");
  dobc::validate::positive(1e-300, "dt");   // no throw
  dobc::validate::nonnegative(0.0f, "dt");  // no throw
  dobc::validate::positive(5u, "N");        // no throw

  // 3. finiteness in the scalar's own type
  const float fmax = std::numeric_limits<float>::max();
  CHECK(dobc::validate::all_finite(fmax));
  CHECK(!dobc::validate::all_finite(fmax * 2.0f));  // float overflow: inf in float
  CHECK(dobc::validate::all_finite(static_cast<double>(fmax) * 2.0));
  CHECK(!dobc::validate::all_finite(std::numeric_limits<float>::quiet_NaN()));
  CHECK(dobc::validate::all_finite(1e300L * 1e300L) ==
        (std::numeric_limits<long double>::max_exponent10 > 600));
  CHECK(dobc::validate::all_finite(-3));
  Eigen::Matrix<float, 2, 3> F = Eigen::Matrix<float, 2, 3>::Ones();
  CHECK(dobc::validate::all_finite(F));
  F(1, 2) = std::numeric_limits<float>::infinity();
  CHECK(!dobc::validate::all_finite(F));
  CHECK(dobc::validate::all_finite(F.leftCols(2)));
  Eigen::VectorXd D = Eigen::VectorXd::LinSpaced(5, -1.0, 1.0);
  CHECK(dobc::validate::all_finite(D));
  CHECK(dobc::validate::all_finite(Eigen::VectorXd()));
  D(4) = nan;
  CHECK(!dobc::validate::all_finite(D));
  CHECK(!dobc::validate::all_finite(2.0 * D.transpose()));
  CHECK(dobc::validate::all_finite(Eigen::Vector3i(1, 2, 3)));
  return dobc_test::report("test_validate_format");
}
