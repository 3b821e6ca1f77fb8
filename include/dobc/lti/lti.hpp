#pragma once
/// @file
/// Umbrella header of the LTI toolkit (namespace dobc::lti): state-space models, transfer
/// functions and polynomials, realisation, ZOH/Tustin discretisation, frequency response and
/// Bode data, sampled dead time. See docs/lti.md.
#include "dobc/lti/c2d.hpp"
#include "dobc/lti/c2d_hold.hpp"
#include "dobc/lti/delay_line.hpp"
#include "dobc/lti/frequency_response.hpp"
#include "dobc/lti/realization.hpp"
#include "dobc/lti/state_space.hpp"
#include "dobc/lti/step_response.hpp"
#include "dobc/lti/transfer_function.hpp"
