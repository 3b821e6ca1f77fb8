#pragma once
/// @file
/// Umbrella header of the observer families (one header per family).
#include "dobc/observers/ndo.hpp"
