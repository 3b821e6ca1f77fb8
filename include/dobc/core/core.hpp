#pragma once
/// @file
/// Umbrella header of the core: errors, validation, polynomials, fixed-step integrators, Lie
/// derivatives (nested AutoDiff).
#include "dobc/core/entries.hpp"
#include "dobc/core/error.hpp"
#include "dobc/core/integrators.hpp"
#include "dobc/core/lie.hpp"
#include "dobc/core/polynomial.hpp"
#include "dobc/core/power.hpp"
#include "dobc/core/status.hpp"
#include "dobc/core/traits.hpp"
#include "dobc/core/validate.hpp"
