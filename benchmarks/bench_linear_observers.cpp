// ns per sampled step() of the linear observers of Chapter 2 (fixed vs dynamic sizes), and of
// the forward-Euler ESO for comparison. Usage: bench_linear_observers [--repeats N] [--scale S]
#include <cmath>

#include <Eigen/Core>

#include "bench.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"

int main(int argc, char** argv) {
  const dobc_bench::Args args(argc, argv);
  const long n = static_cast<long>(100000 * args.scale);
  using V1 = Eigen::Matrix<double, 1, 1>;
  const double Ts = 1e-3;

  auto bench_eso = [&](auto eso, const char* name) {
    auto r = dobc_bench::measure([&] {
      for (long k = 0; k < n; ++k) {
        eso.step(Ts, V1(std::sin(1e-3 * k)), V1(std::cos(1e-3 * k)));
        dobc_bench::do_not_optimize(eso.state());
      }
    }, n, args.repeats);
    dobc_bench::print(name, r);
  };
  bench_eso(dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts), "LinearEso<2> exact_zoh");
  bench_eso(dobc::LinearEso<2>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::forward_euler),
            "LinearEso<2> forward_euler");
  bench_eso(dobc::LinearEso<>::bandwidth(10.0, 1.0, Ts, dobc::EsoDiscretization::exact_zoh, 2),
            "LinearEso<Dynamic> (n = 2) exact_zoh");

  {
    Eigen::Matrix2d A;
    A << 0, 1, -1, -2;
    auto bench_do = [&](auto obs, auto u, auto x, const char* name) {
      auto r = dobc_bench::measure([&] {
        for (long k = 0; k < n; ++k) {
          x(0) = std::sin(1e-3 * k);
          obs.step(Ts, u, x);
          dobc_bench::do_not_optimize(obs.disturbance_estimate());
        }
      }, n, args.repeats);
      dobc_bench::print(name, r);
    };
    bench_do(dobc::LinearDo<2, 1, 2>(A, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(),
                                     20.0 * Eigen::Matrix2d::Identity(), Ts),
             V1(0.5), Eigen::Vector2d(0.1, 0.2), "LinearDo<2,1,2>");
    bench_do(dobc::LinearDo<>(Eigen::MatrixXd(A), Eigen::MatrixXd(Eigen::Vector2d(0, 1)),
                              Eigen::MatrixXd::Identity(2, 2), 20.0 * Eigen::MatrixXd::Identity(2, 2), Ts),
             Eigen::VectorXd(V1(0.5)), Eigen::VectorXd(Eigen::Vector2d(0.1, 0.2)), "LinearDo<Dynamic>");
  }
  {
    const auto gn = dobc::lti::make_tf({-0.2, 1}, {0.5, 1.5, 1}, 0.1);  // (2.12), PROPOSED values
    auto bench_dob = [&](auto dob, const char* name) {
      auto r = dobc_bench::measure([&] {
        for (long k = 0; k < n; ++k) {
          dob.step(Ts, std::sin(1e-3 * k), std::cos(1e-3 * k));
          dobc_bench::do_not_optimize(dob.disturbance_estimate());
        }
      }, n, args.repeats);
      dobc_bench::print(name, r);
    };
    bench_dob(dobc::FrequencyDob<2, 2>(gn, dobc::q_binomial(1, 0.2), Ts), "FrequencyDob<2,2> (2.12), 100-sample delay");
    bench_dob(dobc::FrequencyDob<>(gn, dobc::q_binomial(1, 0.2), Ts), "FrequencyDob<Dynamic> (2.12)");
    bench_dob(dobc::fopdt_dob(9.98, 11.965, 1.8, 0.3, 1.0 / 6.0), "FopdtDob (10.29), Ts = 1/6 min");
  }
  return 0;
}
