#pragma once
/// @file
/// Umbrella header of the controllers: the controller concept and its adapters (law, Decimated,
/// Cascade), the composite DOBC templates (Dobc: u = u_b + K_d d̂; Ndobc: u = κ(x, d̂)), state feedback, the Chapter 1 regulators, the Chapter 7 NDOBRC family (NDIC, NDIC+I, prefilter), the Chapter 8 arbitrary-relative-degree NDOBC, the linear ADRC builder (make_adrc_loop), the Chapter 14 explicit NMPC (Enmpc, make_enmpc_dobc), the Chapter 15 DOBRC with state and output disturbance observers (make_linear_dobrc).
#include "dobc/controllers/adrc.hpp"
#include "dobc/controllers/arbitrary_degree.hpp"
#include "dobc/controllers/composite.hpp"
#include "dobc/controllers/controller.hpp"
#include "dobc/controllers/enmpc.hpp"
#include "dobc/controllers/linear_dobrc.hpp"
#include "dobc/controllers/ndobc.hpp"
#include "dobc/controllers/ndobrc.hpp"
#include "dobc/controllers/setpoint_control.hpp"
#include "dobc/controllers/sliding_mode.hpp"
#include "dobc/controllers/state_feedback.hpp"
