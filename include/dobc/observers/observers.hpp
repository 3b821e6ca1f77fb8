#pragma once
/// @file
/// Umbrella header of the observer families (one header per family).
#include "dobc/observers/bank.hpp"
#include "dobc/observers/finite_time.hpp"
#include "dobc/observers/high_gain.hpp"
#include "dobc/observers/frequency_dob.hpp"
#include "dobc/observers/geso.hpp"
#include "dobc/observers/high_order.hpp"
#include "dobc/observers/linear_do.hpp"
#include "dobc/observers/linear_eso.hpp"
#include "dobc/observers/ndo.hpp"
#include "dobc/observers/output_do.hpp"
