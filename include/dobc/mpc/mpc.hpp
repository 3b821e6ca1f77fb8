#pragma once
/// @file
/// Umbrella header of the model-predictive-control building blocks (Chapters 10, 11): the
/// dense dual active-set QP solver and dynamic matrix control.
#include "dobc/mpc/dmc.hpp"
#include "dobc/mpc/qp.hpp"
