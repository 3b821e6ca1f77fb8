#pragma once
/// @file
/// Umbrella header of the model-predictive-control building blocks: the dense dual active-set
/// QP solver (Chapters 10, 11).
#include "dobc/mpc/qp.hpp"
