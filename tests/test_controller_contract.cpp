// The run-time contract (docs/design.md, "The run-time contract"; issue 27 items 3 and 10) of
// the controller families not covered by their own tests (test_sliding_mode, test_ndobc,
// test_ndobrc run the same checks there), with tests/support/controller_contract.hpp:
//  - the PMSM current loop (DqCurrentLoop of the current ESOC, Chapter 13): iq = DBL_MAX is
//    accepted by the d axis and rejected by the q axis (the ESO's command overflows), so the
//    d axis must be restored; a q axis without status() that returns NaN is restored too;
//  - the adapters OnChannel, Clamped, InputCopies over an Ndobc: a bad sample is rejected
//    with the child's status, the wrapper returns its previous output, status(), snapshot
//    and check_sample_time(Ts) are forwarded; a run-time-sized measurement without channel I
//    is rejected_size (item 10);
//  - the arbitrary-degree family of Chapter 8: DecouplingIntegralControl and the NDOBC with
//    x = DBL_MAX (the Lie derivatives overflow: no command, not u = 0 with status ok);
//  - an observer that cannot be assigned (a const member) but has a Snapshot: the sample
//    with a non-finite command is rejected and the observer's step undone.
// Each: the run with the bad sample equals the run without it bit for bit, the bad sample
// allocates nothing, snapshot / save / restore repeat a run bit for bit.
#include <cfloat>
#include <type_traits>
#include <cmath>
#include <limits>
#include <vector>

#include "../examples/scenarios/ch08.hpp"
#include "dobc/controllers/adapters.hpp"
#include "dobc/controllers/arbitrary_degree.hpp"
#include "dobc/controllers/ndobc.hpp"
#include "dobc/controllers/pmsm.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "support/alloc_counter.hpp"
#include "support/check.hpp"
#include "support/controller_contract.hpp"

namespace {
using dobc::StepStatus;
using V1 = Eigen::Matrix<double, 1, 1>;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

// A stateful single-channel controller without status() (a user's legacy controller): an
// integral of y, the command k η + y, NaN once y exceeds 1e300.
struct NoStatusIntegrator {
  static constexpr int nc = 1;
  using Input = V1;
  using Measurement = V1;
  using Reference = double;
  using State = V1;
  double eta = 0.0;
  V1 u = V1::Zero();
  void start(double, const Input&) {}
  const Input& update(double, double dt, const Measurement& y, const Reference&,
                      const Input&) noexcept {
    eta += dt * y(0);
    u(0) = y(0) > 1e300 ? std::numeric_limits<double>::quiet_NaN() : 2.0 * eta + y(0);
    return u;
  }
  State state() const { return V1(eta); }
};

// u = 10 (r - y) - f̂ over a first-order ESO: 10 y overflows for y > DBL_MAX / 10
struct EsoKappa {
  double operator()(double, const V1& y, double r, const V1& f) const noexcept {
    return 10.0 * (r - y(0)) - f(0);
  }
};
// An observer that cannot be assigned (a const member, as an observer built from C++17
// lambdas): it gives its run-time state as a Snapshot (the contract), which Ndobc's
// checkpoint uses.
struct UnassignableObserver {
  static constexpr int nz = 1, nd = 1;
  using State = V1;
  using Input = V1;
  using Measurement = V1;
  using Disturbance = V1;
  const double gain = 0.5;
  V1 z = V1::Zero();
  StepStatus step(double, const V1& u, const V1& y) noexcept {
    if (!std::isfinite(u(0)) || !std::isfinite(y(0))) return StepStatus::rejected_nonfinite;
    z(0) += gain * (y(0) - z(0));
    return StepStatus::ok;
  }
  const V1& disturbance_estimate() const { return z; }
  const V1& state() const { return z; }
  struct Snapshot {
    V1 z;
  };
  Snapshot snapshot() const { return Snapshot{z}; }
  void save(Snapshot& s) const noexcept { s.z = z; }
  void restore(const Snapshot& s) noexcept { z = s.z; }
};
static_assert(!std::is_copy_assignable_v<UnassignableObserver>);

auto eso_ndobc(double Ts) {
  auto eso = dobc::LinearEso<1>::bandwidth(20.0, 1.0, Ts);
  eso.initialize(V1(0.1));
  return dobc::make_ndobc<double>(eso, EsoKappa{});
}
}  // namespace

int main() {
  const double Ts = 1e-3;
  // ---- PMSM: the d-q current loop of the current ESOC -----------------------------------
  {
    const dobc::plants::Pmsm motor;
    const dobc::PmsmEsocGains g;
    const auto loop = dobc::make_current_esoc(motor, g);
    const auto dq = loop.controller().inner();  // DqCurrentLoop<IntegralControl, EsoProportional>
    std::vector<V3> ys;
    for (int k = 0; k < 60; ++k)
      ys.emplace_back(0.01 * std::sin(0.1 * k), 0.5 + 0.02 * std::cos(0.07 * k), 10.0);
    const V2 u0 = V2::Zero();
    dobc_test::check_bad_sample_skipped("DqCurrentLoop iq = DBL_MAX", dq, u0, g.Ts, ys, 0.6, 20,
                                        V3(0.0, DBL_MAX, 10.0), StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("DqCurrentLoop id = DBL_MAX", dq, u0, g.Ts, ys, 0.6, 20,
                                        V3(DBL_MAX, 0.5, 10.0), StepStatus::rejected_nonfinite);
    dobc_test::check_bad_sample_skipped("DqCurrentLoop NaN", dq, u0, g.Ts, ys, 0.6, 20,
                                        V3(0.0, std::nan(""), 10.0),
                                        StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("DqCurrentLoop", dq, u0, g.Ts, ys, 0.6, 30);
    dq.check_sample_time(g.Ts);  // the current ESO was discretised for g.Ts
    CHECK_THROWS_NAMING(dq.check_sample_time(2.0 * g.Ts), "Ts");
    // a q axis without status(): its NaN command rejects the sample, both axes restored
    using Dq = dobc::DqCurrentLoop<dobc::IntegralControl, NoStatusIntegrator>;
    const Dq dq2(dobc::IntegralControl(5000.0, 25.0, 0.0, 1.0 / 25.0), NoStatusIntegrator{});
    dobc_test::check_bad_sample_skipped("DqCurrentLoop, a q axis without status()", dq2, u0,
                                        g.Ts, ys, 0.6, 20, V3(0.0, 2e300, 10.0),
                                        StepStatus::rejected_nonfinite);
  }

  // ---- adapters over an Ndobc (ESO, u = 10 (r - y) - f̂) ---------------------------------
  {
    std::vector<V3> ys;
    for (int k = 0; k < 60; ++k) ys.emplace_back(9.0, -1.0, 0.1 + 0.05 * std::sin(0.2 * k));
    const V1 u0 = V1::Zero();
    auto obs_accepted = [](const auto& c) {
      return c.inner().last_observer_status() == StepStatus::ok;
    };
    const auto on = dobc::on_channel<2, V3>(eso_ndobc(Ts));
    // y(2) = DBL_MAX: the ESO accepts it (its gains are < 1 per sample), 10 y overflows
    dobc_test::check_bad_sample_skipped("OnChannel DBL_MAX", on, u0, Ts, ys, 0.2, 20,
                                        V3(9.0, -1.0, DBL_MAX), StepStatus::rejected_nonfinite,
                                        obs_accepted, "the ESO accepted the step (restore path)");
    dobc_test::check_bad_sample_skipped("OnChannel NaN", on, u0, Ts, ys, 0.2, 20,
                                        V3(9.0, -1.0, std::nan("")),
                                        StepStatus::rejected_nonfinite);
    // a NaN on a channel the child does not read is not the child's business
    dobc_test::check_save_restore("OnChannel", on, u0, Ts, ys, 0.2, 30);
    on.check_sample_time(Ts);
    CHECK_THROWS_NAMING(on.check_sample_time(3.0 * Ts), "Ts");

    std::vector<V1> y1;
    for (const V3& y : ys) y1.emplace_back(y(2));
    const auto cl = dobc::clamped(eso_ndobc(Ts), -0.5, 0.5);
    dobc_test::check_bad_sample_skipped("Clamped DBL_MAX", cl, u0, Ts, y1, 0.2, 20, V1(DBL_MAX),
                                        StepStatus::rejected_nonfinite, obs_accepted,
                                        "the ESO accepted the step (restore path)");
    dobc_test::check_save_restore("Clamped", cl, u0, Ts, y1, 0.2, 30);
    CHECK_THROWS_NAMING(cl.check_sample_time(0.5 * Ts), "Ts");
    {  // the clamped command and the forwarded status
      auto c = cl;
      c.start(0.0, u0);
      V1 u = c.update(0.0, 0.0, V1(-3.0), 0.2, u0);  // 10 (0.2 + 3) - 0 = 32 -> 0.5
      CHECK(u(0) == 0.5 && c.status() == StepStatus::ok);
      const V1 held = u;
      u = c.update(1.5 * Ts, 1.5 * Ts, V1(0.1), 0.2, u);  // not a whole number of samples
      CHECK(c.status() == StepStatus::rejected_sample_time);
      CHECK(c.inner().status() == StepStatus::rejected_sample_time);
      CHECK(u(0) == held(0));
    }

    const auto ic = dobc::input_copies<0, 0>(eso_ndobc(Ts));
    dobc_test::check_bad_sample_skipped("InputCopies DBL_MAX", ic, V2::Zero().eval(), Ts, y1, 0.2,
                                        20, V1(DBL_MAX), StepStatus::rejected_nonfinite,
                                        obs_accepted, "the ESO accepted the step (restore path)");
    dobc_test::check_save_restore("InputCopies", ic, V2::Zero().eval(), Ts, y1, 0.2, 30);
    CHECK_THROWS_NAMING(ic.check_sample_time(2.0 * Ts), "Ts");

    // item 10: a run-time-sized measurement without channel 2 is rejected_size, C not called
    {
      auto c = dobc::on_channel<2, Eigen::VectorXd>(eso_ndobc(Ts));
      c.start(0.0, u0);
      Eigen::VectorXd y3(3), y2(2);
      y3 << 9.0, -1.0, 0.1;
      y2 << 9.0, -1.0;
      V1 u = c.update(0.0, 0.0, y3, 0.2, u0);
      u = c.update(Ts, Ts, y3, 0.2, u);
      const V1 held = u;
      const auto z = c.state();
      long allocs = 0;
      {
        dobc_test::AllocGuard g;
        u = c.update(2 * Ts, Ts, y2, 0.2, u);
        allocs = g.count();
      }
      CHECK(allocs == 0);
      CHECK(c.status() == StepStatus::rejected_size);
      CHECK(u(0) == held(0) && dobc_test::same_bits_vec(c.state(), z));
      u = c.update(2 * Ts, Ts, y3, 0.2, u);
      CHECK(c.status() == StepStatus::ok);
    }
    // a child without status(): its NaN command is rejected by the wrapper (previous output)
    {
      auto c = dobc::clamped(NoStatusIntegrator{}, -1.0, 1.0);
      c.start(0.0, u0);
      V1 u = c.update(0.0, 0.0, V1(0.2), 0.0, u0);
      const V1 held = u;
      u = c.update(Ts, Ts, V1(2e300), 0.0, u);
      CHECK(c.status() == StepStatus::rejected_nonfinite && u(0) == held(0));
    }
  }

  // ---- an observer that cannot be assigned: rolled back through its Snapshot --------------
  {
    auto c = dobc::make_ndobc<double>(UnassignableObserver{}, EsoKappa{});
    c.start(0.0, V1::Zero());
    V1 u = c.update(0.0, 0.0, V1(0.1), 0.2, V1::Zero());
    u = c.update(Ts, Ts, V1(0.1), 0.2, u);
    CHECK(c.status() == StepStatus::ok);
    const V1 held = u;
    const double z_before = c.observer().state()(0);
    u = c.update(2 * Ts, Ts, V1(0.5 * DBL_MAX), 0.2, u);  // z = 0.25 DBL_MAX, 10 y = Inf
    CHECK(c.status() == StepStatus::rejected_nonfinite && u(0) == held(0));
    CHECK(c.last_observer_status() == StepStatus::ok);  // it took the step ...
    CHECK(c.observer().state()(0) == z_before);         // ... and the step was undone
  }

  // ---- Chapter 8: integral control (8.66) and the NDOBC (8.51) ---------------------------
  {
    const ch08::Setup su;
    using X = ch08::X;
    std::vector<X> xs;
    for (int k = 0; k < 50; ++k)
      xs.emplace_back(0.1 * std::sin(0.1 * k), 0.2 * std::cos(0.05 * k), 0.01 * k, -0.02 * k);
    X x_max = xs[0];
    x_max(0) = DBL_MAX;  // f2 = b24 x4 + a21 x1^2 overflows: no command exists
    const auto ic = dobc::make_decoupling_integral_control(ch08::make_design(su), su.ci);
    const V2 u0 = V2::Zero();
    dobc_test::check_bad_sample_skipped("DecouplingIntegralControl DBL_MAX", ic, u0, Ts, xs, su.r,
                                        20, x_max, StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("DecouplingIntegralControl", ic, u0, Ts, xs, su.r, 30);
    const auto nd = dobc::make_arbitrary_degree_ndobc(ch08::make_ndo(su), ch08::make_design(su));
    dobc_test::check_bad_sample_skipped("arbitrary-degree NDOBC DBL_MAX", nd, u0, Ts, xs, su.r, 20,
                                        x_max, StepStatus::rejected_nonfinite);
    dobc_test::check_save_restore("arbitrary-degree NDOBC", nd, u0, Ts, xs, su.r, 30);
    // the design's checked law: finite terms, finite = true; the baseline as before
    const auto design = ch08::make_design(su);
    bool finite = false;
    const V2 ub = design.baseline(xs[3], su.r, finite);
    CHECK(finite && dobc_test::same_bits_vec(ub, design.baseline(xs[3], su.r)));
    design.baseline(x_max, su.r, finite);
    CHECK(!finite);
    CHECK(design.baseline(x_max, su.r).isZero(0.0));  // the unchecked overload: u = 0
  }
  return dobc_test::report("test_controller_contract");
}
