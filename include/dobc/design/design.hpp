#pragma once
/// @file
/// Umbrella header of the design toolkit (namespace dobc::design): Ackermann, PBH controllability tests,
/// Hurwitz tests and characteristic polynomials, Lyapunov/Sylvester equations, CARE, LQR
/// (+ integral action), pole placement, bandwidth (binomial) gains, disturbance compensation
/// gains, the harmonic NDO gain of Theorem 3.2, the generalized ESO gain (Chapter 6), the
/// ENMPC horizon matrices and gain (Chapter 14).
/// See docs/design-toolkit.md.
#include "dobc/design/ackermann.hpp"
#include "dobc/design/bandwidth.hpp"
#include "dobc/design/care.hpp"
#include "dobc/design/compensation_gain.hpp"
#include "dobc/design/controllability.hpp"
#include "dobc/design/enmpc.hpp"
#include "dobc/design/geso.hpp"
#include "dobc/design/harmonic_gain.hpp"
#include "dobc/design/hurwitz.hpp"
#include "dobc/design/lqr.hpp"
#include "dobc/design/lyapunov.hpp"
#include "dobc/design/place.hpp"
