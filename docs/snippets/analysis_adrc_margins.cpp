// "What does the observer do to my margins?" and "how high can I set its bandwidth?" for the
// README's ADRC loop (mass-spring-damper m = 2, c = 0.5, k = 3; b0 = 1/2, w_c = 10, w_o = 40,
// Ts = 1 ms), before it runs: the exact equivalent linear controller of the composed loop, its
// margins with the plant's linear model, and the largest w_o that keeps 40 degrees of phase
// margin with two samples of input delay. Built and run by ctest (docs/analysis.md).
#include <cmath>
#include <cstdio>

#include <dobc/dobc.hpp>

int main() {
  namespace an = dobc::analysis;
  dobc::AdrcSettings s;
  s.b0 = 1.0 / 2.0;
  s.omega_c = 10.0;
  s.omega_o = 40.0;
  s.Ts = 1e-3;
  const auto loop = dobc::make_adrc_loop<2>(s);

  // the plant's linear model y = u / (m s^2 + c s + k)
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -3.0 / 2.0, -0.5 / 2.0;
  const dobc::lti::StateSpaceXd plant(A, Eigen::Vector2d(0.0, 1.0 / 2.0),
                                      Eigen::RowVector2d(1.0, 0.0), Eigen::Matrix<double, 1, 1>(0.0));

  // question 1: the margins of the sampled loop (the ESO, the law and the ZOH plant at Ts)
  const an::LinearController k = an::equivalent_controller(loop);
  const an::Margins m = an::SisoLoop(plant, 0.0, k).margins();
  std::printf("GM %.2f (%.1f dB) at %.1f rad/s, PM %.1f deg at %.1f rad/s, delay margin %.1f ms, "
              "1/||S|| = %.2f\n",
              m.gain_margin, 20.0 * std::log10(m.gain_margin), m.gain_margin_w, m.phase_margin_deg,
              m.crossover_w, 1e3 * m.delay_margin, m.modulus_margin);

  // question 2: the largest w_o with PM >= 40 deg when the actuator adds two samples of delay
  an::AdrcTuning q;
  q.plant = plant;
  q.b0 = s.b0;
  q.omega_c = s.omega_c;
  q.Ts = s.Ts;
  q.input_delay = 2e-3;
  q.noise_sigma = 1e-3;  // measurement noise, standard deviation per sample
  q.min_phase_margin_deg = 40.0;
  const an::TuningResult r = an::adrc_max_bandwidth(q, 20.0, 2000.0, 40);
  std::printf("w_o,max = %.1f rad/s (w_o Ts = %.3f): PM %.2f deg, GM %.2f, ||KS|| = %.0f, "
              "RMS u from noise = %.3f\n",
              r.omega_o_max, r.omega_o_max * s.Ts, r.at_max.phase_margin_deg, r.at_max.gain_margin,
              r.at_max.noise_peak, r.at_max.noise_rms_u);
  const bool ok = m.phase_margin_deg > 30.0 && m.gain_margin > 2.0 && std::isfinite(r.omega_o_max) &&
                  std::abs(r.at_max.phase_margin_deg - 40.0) < 1e-4;
  return ok ? 0 : 1;
}
