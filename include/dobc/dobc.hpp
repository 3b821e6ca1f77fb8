#pragma once
/// @file
/// The umbrella header of dobc: every area of the library (the CVODE adapter, which needs
/// SUNDIALS, is included separately from dobc/sundials/cvode.hpp).
#include "dobc/analysis/analysis.hpp"
#include "dobc/controllers/adrc.hpp"
#include "dobc/controllers/controllers.hpp"
#include "dobc/core/core.hpp"
#include "dobc/design/design.hpp"
#include "dobc/lti/lti.hpp"
#include "dobc/loop/loop.hpp"
#include "dobc/mpc/mpc.hpp"
#include "dobc/sim/sim.hpp"
#include "dobc/observers/observers.hpp"
