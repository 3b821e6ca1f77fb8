#pragma once
/// @file
/// Umbrella header of the loop-analysis toolkit (namespace dobc::analysis, above lti/ and
/// design/): the exact equivalent linear controller of a linear composition, the loop
/// functions, margins and norms of a loop with the plant's linear model, and the observer
/// bandwidth tuning aid. See docs/analysis.md.
#include "dobc/analysis/equivalent_controller.hpp"
#include "dobc/analysis/loop_analysis.hpp"
#include "dobc/analysis/tuning.hpp"
