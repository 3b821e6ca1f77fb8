// Chapter 14 in simulation (the book's results are flight tests): the small-scale helicopter
// (14.1)-(14.9) with PROPOSED derivatives under the explicit NMPC (14.44), alone and with the
// disturbance observer (14.47) in the composite law (14.54).
//  - Figure 14.4: circle tracking with wind (x-y trajectory, as the book draws it: fig_14_4.csv
//    holds x and y against time for the reference, ENMPC and ENMPC + DO, and its .meta asks
//    scripts/plot_figures.py for the x-y mode), Figures 14.5-14.6: δ_lat, δ_lon;
//  - Figures 14.7-14.10: hover at the origin under constant trim errors and trim-attitude
//    forces, ENMPC alone, the observer's estimate switched into the law at 25 s, wind from
//    60 s: position, disturbance estimates, controls, attitude.
// Usage: ch14_helicopter [--out DIR]
#include <cmath>
#include <cstdio>
#include <string>

#include "dobc/sim/cli.hpp"
#include "scenarios/ch14.hpp"

int main(int argc, char** argv) try {
  const std::string dir = dobc::sim::output_dir(argc, argv, "figures/ch14_helicopter");
  const ch14::Setup su;
  dobc::sim::Summary sum;
  sum.add("labels",
          "FOUND: model structure (14.1)-(14.9), rho = [4 4 4 2], ENMPC law (14.44), NDO (14.47), "
          "u = u_tilde - u0_hat (14.54); FOUND/derived: closed-form K (parameters.md g). "
          "PROPOSED: every helicopter derivative, T = 1 s, r = 2, DO gains -l g2 = -diag(2,2,2,5,5,5), "
          "trims (0.05, 0.05, 0.03), wind 0.5 m/s^2, circle radius 2 m / 25 s lap, Ts = 0.01 s. "
          "Simulation; the book's results are flight tests");
  const ch14::Law law = ch14::make_law(su);
  for (int k = 0; k < 4; ++k) sum.add("K_position_" + std::to_string(k), law.gain()(0, k));
  for (int k = 0; k < 2; ++k) sum.add("K_yaw_" + std::to_string(k), law.gain()(3, 12 + k));

  // ---- Figures 14.4-14.6: circle tracking with wind --------------------------------------
  const ch14::X x0 = ch14::circle_start(su);
  const ch14::Trace a = ch14::run(su, ch14::make_enmpc_loop(su), ch14::circle_reference(su),
                                  ch14::constant_disturbance(su.d), x0, su.t_end, 5);
  const ch14::Trace b = ch14::run(su, ch14::make_enmpc_do_loop(su, x0), ch14::circle_reference(su),
                                  ch14::constant_disturbance(su.d), x0, su.t_end, 5);
  dobc::sim::Log f4{"x_reference", "x_enmpc", "x_enmpcdo", "y_reference", "y_enmpc", "y_enmpcdo"};
  dobc::sim::Log f5{"lat_enmpcdo", "lat_enmpc"};
  dobc::sim::Log f6{"lon_enmpcdo", "lon_enmpc"};
  const auto& t = a.log.time();
  for (std::size_t i = 0; i < t.size(); ++i) {
    auto A = [&](const char* c) { return a.log.column(c)[i]; };
    auto B = [&](const char* c) { return b.log.column(c)[i]; };
    f4.record(t[i], {A("xr"), A("x"), B("x"), A("yr"), A("y"), B("y")});
    f5.record(t[i], {B("lat"), A("lat")});
    f6.record(t[i], {B("lon"), A("lon")});
  }
  dobc::sim::write_csv(dir + "/fig_14_4.csv", f4);
  dobc::sim::write_meta(dir + "/fig_14_4.meta",
                        "Figure 14.4: circle tracking with wind, ENMPC and ENMPC + DO "
                        "(simulation; x-y trajectory)",
                        "xy = x, y\nylabel.x = x position (m)\nylabel.y = y position (m)\n"
                        "ylim.x = -2.5, 2.5\nylim.y = -2.5, 2.5\n");
  dobc::sim::write_csv(dir + "/fig_14_5.csv", f5);
  dobc::sim::write_meta(dir + "/fig_14_5.meta", "Figure 14.5: lateral cyclic, circle with wind",
                        "ylabel.lat = delta_lat\nylim.lat = -0.4, 0.4\n");
  dobc::sim::write_csv(dir + "/fig_14_6.csv", f6);
  dobc::sim::write_meta(dir + "/fig_14_6.meta",
                        "Figure 14.6: longitudinal cyclic, circle with wind",
                        "ylabel.lon = delta_lon\nylim.lon = -0.4, 0.4\n");
  sum.add("tracking.rms_xy_error_25_50s.enmpc", ch14::rms_xy_error(a, 25.0, 50.0));
  sum.add("tracking.rms_xy_error_25_50s.enmpc_do", ch14::rms_xy_error(b, 25.0, 50.0));
  sum.add("tracking.max_abs_x_error_25_50s.enmpc", ch14::max_dev(a, "x", "xr", 25.0, 50.0));
  sum.add("tracking.max_abs_x_error_25_50s.enmpc_do", ch14::max_dev(b, "x", "xr", 25.0, 50.0));
  sum.add("tracking.max_abs_y_error_25_50s.enmpc", ch14::max_dev(a, "y", "yr", 25.0, 50.0));
  sum.add("tracking.max_abs_y_error_25_50s.enmpc_do", ch14::max_dev(b, "y", "yr", 25.0, 50.0));
  for (const char* c : {"lat", "lon"}) {
    const auto ra = ch14::range_of(a, c, 0.0, 50.0), rb = ch14::range_of(b, c, 0.0, 50.0);
    sum.add(std::string("tracking.") + c + "_min.enmpc", ra.first);
    sum.add(std::string("tracking.") + c + "_max.enmpc", ra.second);
    sum.add(std::string("tracking.") + c + "_min.enmpc_do", rb.first);
    sum.add(std::string("tracking.") + c + "_max.enmpc_do", rb.second);
  }
  for (const char* c : {"dhx", "dhy", "dhz", "dhlat", "dhlon", "dhped"})
    sum.add(std::string("tracking.") + c + "_at_50s.enmpc_do", b.log.column(c).back());
  sum.add("tracking.rejected_samples", a.log.column("rejected").back() + b.log.column("rejected").back());

  // ---- Figures 14.7-14.10: hover, observer switched in at 25 s, wind from 60 s ------------
  const ch14::Hover hv;
  const ch14::X xh = ch14::hover_state(0.0, 0.0, -1.0);
  const ch14::Ref wh = ch14::hover_reference(0.0, 0.0, -1.0);
  auto href = [wh] { return dobc::signals::smooth([wh](double) { return wh; }); };
  const ch14::Trace h1 = ch14::run(su, ch14::make_switched_loop(su, xh, hv.t_on), href(),
                                   ch14::hover_disturbance(su, hv), xh, hv.t_end, 5);
  const ch14::Trace h0 = ch14::run(su, ch14::make_enmpc_loop(su), href(),
                                   ch14::hover_disturbance(su, hv), xh, hv.t_end, 5);
  dobc::sim::Log f7{"x_enmpcdo", "x_enmpc", "y_enmpcdo", "y_enmpc", "z_enmpcdo", "z_enmpc"};
  dobc::sim::Log f8{"d_x", "d_y", "d_z"};
  dobc::sim::Log f9{"lat_enmpcdo", "lon_enmpcdo", "ped_enmpcdo", "col_enmpcdo"};
  dobc::sim::Log f10{"attitude_phi", "attitude_theta"};
  const auto& th = h1.log.time();
  for (std::size_t i = 0; i < th.size(); ++i) {
    auto A = [&](const char* c) { return h1.log.column(c)[i]; };
    auto B = [&](const char* c) { return h0.log.column(c)[i]; };
    f7.record(th[i], {A("x"), B("x"), A("y"), B("y"), A("z") + 1.0, B("z") + 1.0});
    f8.record(th[i], {A("dhx"), A("dhy"), A("dhz")});
    f9.record(th[i], {A("lat"), A("lon"), A("ped"), A("col")});
    f10.record(th[i], {A("phi"), A("theta")});
  }
  dobc::sim::write_csv(dir + "/fig_14_7.csv", f7);
  dobc::sim::write_meta(dir + "/fig_14_7.meta",
                        "Figure 14.7: hover, ENMPC alone, the DO switched in at 25 s, wind from "
                        "60 s (simulation; z about -1 m); the ENMPC-alone run for comparison",
                        "ylabel.x = x (m)\nylabel.y = y (m)\nylabel.z = z + 1 (m)\n"
                        "ylim.x = -1, 0.5\nylim.y = -1, 0.5\nylim.z = -1, 0.5\n");
  dobc::sim::write_csv(dir + "/fig_14_8.csv", f8);
  dobc::sim::write_meta(dir + "/fig_14_8.meta",
                        "Figure 14.8: force disturbances estimated by the DO (m/s^2)",
                        "ylabel.d = d_hat (m/s^2)\nylim.d = -1, 0.8\n");
  dobc::sim::write_csv(dir + "/fig_14_9.csv", f9);
  dobc::sim::write_meta(dir + "/fig_14_9.meta", "Figure 14.9: control signals in hover",
                        "ylim.lat = -0.2, 0.2\nylim.lon = -0.2, 0.2\nylim.ped = -0.2, 0.2\n"
                        "ylim.col = -0.2, 0.2\n");
  dobc::sim::write_csv(dir + "/fig_14_10.csv", f10);
  dobc::sim::write_meta(dir + "/fig_14_10.meta", "Figure 14.10: attitude in hover (rad)",
                        "ylabel.attitude = attitude (rad)\nylim.attitude = -0.08, 0.08\n");
  {
    const std::size_t i25 = ch14::index_at(h1, hv.t_on - 1e-6) - 1, i60 = ch14::index_at(h1, 59.99);
    sum.add("hover.enmpc_offset_at_25s.x", h1.log.column("x")[i25]);
    sum.add("hover.enmpc_offset_at_25s.y", h1.log.column("y")[i25]);
    sum.add("hover.enmpc_offset_at_25s.z", h1.log.column("z")[i25] + 1.0);
    sum.add("hover.enmpc_do_error_at_60s.x", h1.log.column("x")[i60]);
    sum.add("hover.enmpc_do_error_at_60s.y", h1.log.column("y")[i60]);
    sum.add("hover.enmpc_do_error_at_60s.z", h1.log.column("z")[i60] + 1.0);
    sum.add("hover.dhat_x_at_60s", h1.log.column("dhx")[i60]);
    sum.add("hover.dhat_y_at_60s", h1.log.column("dhy")[i60]);
    const double g = su.params.g, tt = h1.log.column("theta")[i60], pp = h1.log.column("phi")[i60];
    sum.add("hover.theta_at_60s", tt);
    sum.add("hover.phi_at_60s", pp);
    sum.add("hover.eq_14_75_g_sin_theta", g * std::sin(tt));
    sum.add("hover.eq_14_75_minus_g_cos_theta_sin_phi", -g * std::cos(tt) * std::sin(pp));
    sum.add("hover.enmpc_do_error_at_100s.x", h1.log.column("x").back());
    sum.add("hover.enmpc_alone_error_at_100s.x", h0.log.column("x").back());
    sum.add("hover.dhat_x_at_100s", h1.log.column("dhx").back());
    sum.add("hover.peak_abs_x_after_wind.enmpc_do", ch14::max_dev(h1, "x", "xr", 60.0, 100.0));
    sum.add("hover.peak_abs_x_after_wind.enmpc", ch14::max_dev(h0, "x", "xr", 60.0, 100.0));
  }

  // ---- Figures 14.11-14.12: pirouette at 120 deg/s -----------------------------------------
  {
    const ch14::Pirouette pr;
    const double g = su.params.g;
    ch14::D d0 = su.d;
    d0(0) = g * std::sin(hv.theta0);
    d0(1) = -g * std::cos(hv.theta0) * std::sin(hv.phi0);
    d0(2) = 0.0;
    const ch14::X xp = ch14::pirouette_start(pr);
    const ch14::Trace p1 = ch14::run(
        su, ch14::make_enmpc_do_loop(su, xp, pr.t0, d0),
        dobc::signals::smooth([pr](double t) { return pr(t); }), ch14::constant_disturbance(d0),
        xp, pr.t1, 1, pr.t0);
    dobc::sim::Log f11{"x_reference", "x_helicopter", "y_reference", "y_helicopter"};
    // Figure 14.12's δ_col axis (0 … 0.5) shows the absolute collective: δ_col,0 + δ_col.
    const double col0 = su.params.hover_collective();
    dobc::sim::Log f12{"lat", "lon", "ped", "col_absolute"};
    const auto& tp = p1.log.time();
    for (std::size_t i = 0; i < tp.size(); i += 2) {
      auto A = [&](const char* c) { return p1.log.column(c)[i]; };
      f11.record(tp[i], {A("xr"), A("x"), A("yr"), A("y")});
      f12.record(tp[i], {A("lat"), A("lon"), A("ped"), col0 + A("col")});
    }
    dobc::sim::write_csv(dir + "/fig_14_11.csv", f11);
    dobc::sim::write_meta(dir + "/fig_14_11.meta",
                          "Figure 14.11: pirouette at 120 deg/s along a straight line, ENMPC + DO "
                          "(simulation; x-y trajectory)",
                          "xy = x, y\nylabel.x = x position (m)\nylabel.y = y position (m)\n"
                          "ylim.x = -1.5, 1.5\nylim.y = -1, 1\n");
    dobc::sim::write_csv(dir + "/fig_14_12.csv", f12);
    dobc::sim::write_meta(dir + "/fig_14_12.meta", "Figure 14.12: control signals in the pirouette",
                          "ylim.lat = -0.5, 0.5\nylim.lon = -0.5, 0.5\nylim.ped = -0.5, 0.5\n"
                          "ylim.col = 0, 0.5\n"
                          "ylabel.col = δcol absolute\n");
    sum.add("pirouette.max_abs_x_error", ch14::max_dev(p1, "x", "xr", pr.t0, pr.t1));
    sum.add("pirouette.max_abs_y_error", ch14::max_dev(p1, "y", "yr", pr.t0, pr.t1));
    for (const char* c : {"lat", "lon", "ped", "col"}) {
      const auto r = ch14::range_of(p1, c, pr.t0, pr.t1);
      sum.add(std::string("pirouette.") + c + "_min", r.first);
      sum.add(std::string("pirouette.") + c + "_max", r.second);
    }
    sum.add("pirouette.hover_collective", col0);
    sum.add("pirouette.col_absolute_min", col0 + ch14::range_of(p1, "col", pr.t0, pr.t1).first);
    sum.add("pirouette.col_absolute_max", col0 + ch14::range_of(p1, "col", pr.t0, pr.t1).second);
    sum.add("pirouette.rejected_samples", p1.log.column("rejected").back());
  }

  sum.write(dir + "/summary.txt");
  std::printf("ch14_helicopter: wrote %s/fig_14_{4..12}.csv and summary.txt\n",
              dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ch14_helicopter: %s\n", e.what());
  return 1;
}
