#pragma once
/// @file
/// Small-scale helicopter of Chapter 14 ((14.1)-(14.9); Liu, Chen & Andrews, Control Eng.
/// Practice 20(3), 2012), with the collective dynamically extended by two integrators.
///
/// State (14): x = [x, y, z (inertial position, NED, m), u, v, w (body velocities, m/s),
/// φ, θ, ψ (roll, pitch, yaw, rad), p, q, r (body rates, rad/s), δ_col, δ̇_col].
/// Input (4): [δ_lat, δ_lon, δ̈_col, δ_ped] (normalised servo inputs; δ̈_col the new input of the
/// dynamic extension). Disturbance (6): [d_x, d_y, d_z (body forces per unit mass, m/s²),
/// d_lat, d_lon, d_ped (trim errors on the input channels)].
/// @f[ \dot p_i = R_{ib}(\phi,\theta,\psi)\,[u\ v\ w]^T \qquad (14.1)\text{-}(14.3) @f]
/// @f[ \dot u = vr - wq - g\sin\theta + d_x,\quad \dot v = wp - ur + g\sin\phi\cos\theta + d_y,\quad
///     \dot w = uq - vp + g\cos\theta\cos\phi + T + d_z \qquad (14.4) @f]
/// @f[ \dot\phi = p + (q\sin\phi + r\cos\phi)\tan\theta,\quad \dot\theta = q\cos\phi - r\sin\phi,\quad
///     \dot\psi = (q\sin\phi + r\cos\phi)/\cos\theta \qquad (14.19) @f]
/// @f[ \dot p = -L_{pq} + L_{lat}(\delta_{lat} + d_{lat}) + L_{lon}(\delta_{lon} + d_{lon}),\quad
///     \dot q = -M_{pq} + M_{lat}(\delta_{lat} + d_{lat}) + M_{lon}(\delta_{lon} + d_{lon}), @f]
/// @f[ \dot r = N_r r + N_{col}\delta_{col} + N_{ped}(\delta_{ped} + d_{ped}) \qquad (14.7) @f]
/// with the flapping approximation (14.6) a = −τq + A_lat δ_lat + A_lon δ_lon,
/// b = −τp + B_lat δ_lat + B_lon δ_lon folded in through ṗ = L_b b, q̇ = M_a a:
/// L_lat = L_b B_lat, L_lon = L_b B_lon, M_lat = M_a A_lat, M_lon = M_a A_lon,
/// L_pq = τ L_b p, M_pq = τ M_a q; the heave T = −g + Z_w w + Z_col δ_col (the hover trim −g
/// included, so that δ_col is the collective about hover); N_pr = 0.
/// The vector relative degree of (x, y, z, ψ) with the input above is [4 4 4 2]
/// (l.5196; tests/test_plant_helicopter.cpp finds it from the Lie derivatives).
///
/// Labels: the model structure is the book's (FOUND); **every derivative value is PROPOSED**
/// (parameters.md item g: a roughly 1 kg Trex-class model, normalised servo inputs; the book's
/// identified values are not printed).
///
/// `output_derivatives(x, d_f)` gives what the explicit NMPC (controllers/enmpc.hpp) needs,
/// written out by hand ((14.18)-(14.25), exact for this model, including the Z_w ẅ terms the
/// book's (14.25) drops): Ȳ = [x, ẋ, ẍ, x⃛, y, ..., z, ..., ψ, ψ̇], the drift b of the
/// ρ_i-th derivatives and the decoupling matrix A(x, d_f) (14.25) with
/// [x⁗ y⁗ z⁗ ψ̈]^T = b + A ũ, ũ = [δ_lat + d_lat, δ_lon + d_lon, δ̈_col, δ_ped + d_ped]
/// (14.26), the force disturbances d_f held constant over the horizon. The test checks them
/// against the Lie derivatives of dobc/core/lie.hpp.
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "dobc/core/validate.hpp"

namespace dobc {
namespace plants {

/// The helicopter (file comment).
struct Helicopter {
  static constexpr int nx = 14, nu = 4, nd = 6, ny = 14;
  using State = Eigen::Matrix<double, nx, 1>;
  using Input = Eigen::Matrix<double, nu, 1>;
  using Disturbance = Eigen::Matrix<double, nd, 1>;
  using Output = Eigen::Matrix<double, ny, 1>;  ///< the full state (measured)
  /// State indices.
  enum Index { X = 0, Y, Z, U, V, W, PHI, THETA, PSI, P, Q, R, COL, COL_DOT };

  /// Stability and control derivatives, all PROPOSED (parameters.md item g).
  struct Params {
    double g = 9.81;       ///< gravity [m/s²]
    double tau = 0.08;     ///< rotor time constant τ of (14.6) [s] (PROPOSED)
    double A_lat = 0.0;    ///< flapping a per δ_lat [rad] (PROPOSED)
    double A_lon = 0.25;   ///< flapping a per δ_lon [rad] (PROPOSED)
    double B_lat = 0.25;   ///< flapping b per δ_lat [rad] (PROPOSED)
    double B_lon = 0.0;    ///< flapping b per δ_lon [rad] (PROPOSED)
    double L_b = 600.0;    ///< roll moment per flapping angle b [1/s²] (PROPOSED)
    double M_a = 300.0;    ///< pitch moment per flapping angle a [1/s²] (PROPOSED)
    double N_r = -2.0;     ///< yaw damping [1/s] (PROPOSED)
    double N_ped = 30.0;   ///< yaw per δ_ped [1/s²] (PROPOSED)
    double N_col = 5.0;    ///< yaw per δ_col (torque coupling) [1/s²] (PROPOSED)
    double Z_w = -0.7;     ///< heave damping [1/s] (PROPOSED)
    double Z_col = -30.0;  ///< heave per δ_col [m/s²] (PROPOSED)
    double L_lat() const { return L_b * B_lat; }  ///< L_lat = L_b B_lat = 150 [1/s²]
    double L_lon() const { return L_b * B_lon; }  ///< L_lon = L_b B_lon = 0
    double M_lat() const { return M_a * A_lat; }  ///< M_lat = M_a A_lat = 0
    double M_lon() const { return M_a * A_lon; }  ///< M_lon = M_a A_lon = 75 [1/s²]
    /// The absolute collective at hover, δ_col,0 = −g / Z_col = 0.327 (PROPOSED, as Z_col):
    /// the state's δ_col is the collective about hover; if the rotor's heave acceleration is
    /// linear through zero collective, Z_col δ_col,abs, then T = Z_col (δ_col,0 + δ_col) =
    /// −g + Z_col δ_col, the model's heave term. So δ_col,abs = δ_col,0 + δ_col (what
    /// Figure 14.12's δ_col axis, 0 … 0.5, shows). Infinite for Z_col = 0.
    double hover_collective() const { return -g / Z_col; }
  };
  Params p;

  Helicopter() = default;
  /// @param params the derivatives
  /// @throws dobc::invalid_argument naming the first non-finite parameter ("g", "tau", ...)
  explicit Helicopter(const Params& params) : p(params) { validate_params(p); }
  /// @param q the derivatives to check
  /// @throws dobc::invalid_argument naming the first non-finite parameter
  static void validate_params(const Params& q) {
    const std::pair<const char*, double> all[] = {
        {"g", q.g},         {"tau", q.tau},     {"A_lat", q.A_lat}, {"A_lon", q.A_lon},
        {"B_lat", q.B_lat}, {"B_lon", q.B_lon}, {"L_b", q.L_b},     {"M_a", q.M_a},
        {"N_r", q.N_r},     {"N_ped", q.N_ped}, {"N_col", q.N_col}, {"Z_w", q.Z_w},
        {"Z_col", q.Z_col}};
    for (const auto& e : all) validate::finite(e.second, e.first);
  }

  /// The drift f(x) (generic in the scalar, for core/lie.hpp and the NDO).
  struct F {
    Params p;
    template <class Xv>
    Eigen::Matrix<typename Xv::Scalar, 14, 1> operator()(const Xv& x) const {
      using S = typename Xv::Scalar;
      using std::cos;
      using std::sin;
      const S sf = sin(x(PHI)), cf = cos(x(PHI)), st = sin(x(THETA)), ct = cos(x(THETA)),
              sp = sin(x(PSI)), cp = cos(x(PSI));
      const S u = x(U), v = x(V), w = x(W), pr = x(P), qr = x(Q), rr = x(R);
      const S T = -p.g + p.Z_w * w + p.Z_col * x(COL);
      Eigen::Matrix<S, 14, 1> f;
      // (14.1)-(14.3): ṗ_i = R_ib v_b, R_ib = Rz(ψ) Ry(θ) Rx(φ)
      f(X) = ct * cp * u + (sf * st * cp - cf * sp) * v + (cf * st * cp + sf * sp) * w;
      f(Y) = ct * sp * u + (sf * st * sp + cf * cp) * v + (cf * st * sp - sf * cp) * w;
      f(Z) = -st * u + sf * ct * v + cf * ct * w;
      f(U) = v * rr - w * qr - p.g * st;
      f(V) = w * pr - u * rr + p.g * sf * ct;
      f(W) = u * qr - v * pr + p.g * ct * cf + T;
      const S qs = qr * sf + rr * cf;
      f(PHI) = pr + qs * st / ct;
      f(THETA) = qr * cf - rr * sf;
      f(PSI) = qs / ct;
      f(P) = -p.tau * p.L_b * pr;  // -L_pq
      f(Q) = -p.tau * p.M_a * qr;  // -M_pq
      f(R) = p.N_r * rr + p.N_col * x(COL);
      f(COL) = x(COL_DOT);
      f(COL_DOT) = S(0.0);
      return f;
    }
  };
  /// The input matrix g1 (14 x 4, constant).
  struct G1 {
    Params p;
    template <class Xv>
    Eigen::Matrix<typename Xv::Scalar, 14, 4> operator()(const Xv&) const {
      Eigen::Matrix<typename Xv::Scalar, 14, 4> g;
      g.setZero();
      g(P, 0) = p.L_lat();
      g(P, 1) = p.L_lon();
      g(Q, 0) = p.M_lat();
      g(Q, 1) = p.M_lon();
      g(COL_DOT, 2) = 1.0;
      g(R, 3) = p.N_ped;
      return g;
    }
  };
  /// The disturbance matrix g2 (14 x 6, constant (14.50)).
  struct G2 {
    Params p;
    template <class Xv>
    Eigen::Matrix<typename Xv::Scalar, 14, 6> operator()(const Xv&) const {
      Eigen::Matrix<typename Xv::Scalar, 14, 6> g;
      g.setZero();
      g(U, 0) = 1.0;
      g(V, 1) = 1.0;
      g(W, 2) = 1.0;
      g(P, 3) = p.L_lat();
      g(P, 4) = p.L_lon();
      g(Q, 3) = p.M_lat();
      g(Q, 4) = p.M_lon();
      g(R, 5) = p.N_ped;
      return g;
    }
  };
  /// The outputs h(x) = (x, y, z, ψ).
  struct H {
    template <class Xv>
    Eigen::Matrix<typename Xv::Scalar, 4, 1> operator()(const Xv& x) const {
      return Eigen::Matrix<typename Xv::Scalar, 4, 1>(x(X), x(Y), x(Z), x(PSI));
    }
  };
  /// @return f, g1, g2 with this plant's derivatives
  F f() const { return F{p}; }
  G1 g1() const { return G1{p}; }
  G2 g2() const { return G2{p}; }

  /// ẋ = f(x) + g1 u + g2 d (plant concept).
  /// @param x the state
  /// @param u the input [δ_lat, δ_lon, δ̈_col, δ_ped]
  /// @param d the disturbance [d_x, d_y, d_z, d_lat, d_lon, d_ped]
  /// @return ẋ; never throws
  State derivative(double, const State& x, const Input& u, const Disturbance& d) const {
    State dx = F{p}(x);
    dx(U) += d(0);
    dx(V) += d(1);
    dx(W) += d(2);
    const double ulat = u(0) + d(3), ulon = u(1) + d(4), uped = u(3) + d(5);
    dx(P) += p.L_lat() * ulat + p.L_lon() * ulon;
    dx(Q) += p.M_lat() * ulat + p.M_lon() * ulon;
    dx(R) += p.N_ped * uped;
    dx(COL_DOT) += u(2);
    return dx;
  }
  /// The measurement: the full state.
  Output output(double, const State& x, const Input&, const Disturbance&) const { return x; }

  /// R_ib(φ, θ, ψ), body to inertial (14.3), in x's scalar.
  /// @param x the state
  /// @return the rotation matrix; never throws
  template <class S>
  static Eigen::Matrix<S, 3, 3> rotation(const Eigen::Matrix<S, 14, 1>& x) {
    using std::cos;
    using std::sin;
    const S sf = sin(x(PHI)), cf = cos(x(PHI)), st = sin(x(THETA)), ct = cos(x(THETA)),
            sp = sin(x(PSI)), cp = cos(x(PSI));
    Eigen::Matrix<S, 3, 3> R;
    R << ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp, ct * sp,
        sf * st * sp + cf * cp, cf * st * sp - sf * cp, -st, sf * ct, cf * ct;
    return R;
  }

  /// What the explicit NMPC needs at one state (file comment; controllers/enmpc.hpp's model
  /// concept): Ȳ, the drift b of [x⁗ y⁗ z⁗ ψ̈] and A(x, d_f), in the scalar S of the law
  /// (double, or float for a float EnmpcLaw: docs/precision.md).
  template <class S>
  struct DerivativesOf {
    Eigen::Matrix<S, 14, 1> Y;  ///< [x ẋ ẍ x⃛ | y .. | z .. | ψ ψ̇]
    Eigen::Matrix<S, 4, 1> b;   ///< L_f^{ρ_i} h_i(x, d_f)
    Eigen::Matrix<S, 4, 4> A;   ///< A(x, d_f) (14.25), including the Z_w ẅ terms
  };
  using Derivatives = DerivativesOf<double>;
  /// The output derivatives (14.18)-(14.25) with the force disturbances d_f (d(0..2); the
  /// trim entries d(3..5) are not used: they are part of ũ), computed in x's scalar S (the
  /// derivatives, double, cast to S where they enter).
  /// @param x the state
  /// @param d the disturbance (estimate) [d_x, d_y, d_z, ...]
  /// @param out receives Ȳ, b, A; never throws, allocates nothing
  template <class S, class D>
  void output_derivatives(const Eigen::Matrix<S, 14, 1>& x, const Eigen::MatrixBase<D>& d,
                          DerivativesOf<S>& out) const {
    using V3 = Eigen::Matrix<S, 3, 1>;
    using R3 = Eigen::Matrix<S, 1, 3>;
    using std::cos;
    using std::sin;
    const S g = S(p.g), tau = S(p.tau), L_b = S(p.L_b), M_a = S(p.M_a), N_r = S(p.N_r),
            N_col = S(p.N_col), Z_w = S(p.Z_w), Z_col = S(p.Z_col);
    const Eigen::Matrix<S, 3, 3> Rib = rotation(x);
    const V3 e3(S(0), S(0), S(1));
    const V3 vb(x(U), x(V), x(W)), om(x(P), x(Q), x(R));
    const V3 df(d(0), d(1), d(2));
    const S sf = sin(x(PHI)), cf = cos(x(PHI)), st = sin(x(THETA)), ct = cos(x(THETA));
    const S T = -g + Z_w * x(W) + Z_col * x(COL);
    const V3 s = df + T * e3;  // body specific force without gravity
    // body accelerations with d_f (14.4) and the drift of the rates (14.7)
    const V3 vdot = -om.cross(vb) + g * V3(-st, sf * ct, cf * ct) + s;
    const V3 a_om(-tau * L_b * x(P), -tau * M_a * x(Q), N_r * x(R) + N_col * x(COL));
    Eigen::Matrix<S, 3, 4> Mw;  // ω̇ = a_om + Mw ũ
    Mw << S(p.L_lat()), S(p.L_lon()), S(0), S(0), S(p.M_lat()), S(p.M_lon()), S(0), S(0), S(0),
        S(0), S(0), S(p.N_ped);
    const S Tdot = Z_w * vdot(2) + Z_col * x(COL_DOT);
    const V3 sdot = Tdot * e3;
    // attitude rates (14.19)
    const S qs = x(Q) * sf + x(R) * cf;
    const S phidot = x(P) + qs * st / ct, thetadot = x(Q) * cf - x(R) * sf;
    // ẅ = u̇ q + u q̇ − v̇ p − v ṗ + g d(cθ cφ)/dt + Ṫ: drift part and input row
    const S wdd0 = vdot(0) * x(Q) + x(U) * a_om(1) - vdot(1) * x(P) - x(V) * a_om(0) +
                   g * (-st * thetadot * cf - ct * sf * phidot) + Tdot;
    const Eigen::Matrix<S, 1, 4> wdd_u = x(U) * Mw.row(1) - x(V) * Mw.row(0);
    // position derivatives (14.18), (14.20), (14.23), (14.24)
    const V3 y1 = Rib * vb;
    const V3 y2 = g * e3 + Rib * s;
    const V3 y3 = Rib * (om.cross(s) + sdot);
    const V3 b4 =
        Rib * (om.cross(om.cross(s)) + S(2) * om.cross(sdot) + a_om.cross(s) + Z_w * wdd0 * e3);
    Eigen::Matrix<S, 3, 3> shat;
    shat << S(0), -s(2), s(1), s(2), S(0), -s(0), -s(1), s(0), S(0);
    Eigen::Matrix<S, 3, 4> inner = -shat * Mw;  // (Mw ũ) × s = −ŝ Mw ũ
    inner.row(2) += Z_w * wdd_u;
    inner(2, 2) += Z_col;  // s̈ = (Z_w ẅ + Z_col δ̈_col) e3
    // yaw (14.19), (14.21): ψ̇ = c·ω, ψ̈ = ċ·ω + c·ω̇
    const R3 c(S(0), sf / ct, cf / ct);
    const R3 cphi(S(0), cf / ct, -sf / ct);
    const R3 cth(S(0), sf * st / (ct * ct), cf * st / (ct * ct));
    const R3 cdot = cphi * phidot + cth * thetadot;
    for (int i = 0; i < 3; ++i) {
      out.Y(4 * i) = x(i);
      out.Y(4 * i + 1) = y1(i);
      out.Y(4 * i + 2) = y2(i);
      out.Y(4 * i + 3) = y3(i);
    }
    out.Y(12) = x(PSI);
    out.Y(13) = c.dot(om);
    out.b.template head<3>() = b4;
    out.b(3) = cdot.dot(om) + c.dot(a_om);
    out.A.template topRows<3>() = Rib * inner;
    out.A.row(3) = c * Mw;
  }
};

}  // namespace plants
}  // namespace dobc
