#pragma once
/// @file
/// Umbrella header of the simulation layer: signals, metrics, Log/CSV/Summary, CLI, runner,
/// parallel sweeps.
#include "dobc/sim/cli.hpp"
#include "dobc/sim/log.hpp"
#include "dobc/sim/metrics.hpp"
#include "dobc/sim/runner.hpp"
#include "dobc/sim/signals.hpp"
#include "dobc/sim/sweep.hpp"
