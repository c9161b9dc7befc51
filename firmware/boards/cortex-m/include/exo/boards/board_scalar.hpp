// SPDX-License-Identifier: MIT
// The board's scalar for target images: float on Cortex-M4F, double on M7, Q11.20 fixed point on
// the FPU-less M3, float on the STM32F405 (EXO_BOARD_SCALAR_DOUBLE / _FIXED come from the
// exo_board_scalar target, firmware/boards/cortex-m/CMakeLists.txt).
#pragma once

#include "exo/core/fixed.hpp"

namespace exo::boards {

#if EXO_BOARD_SCALAR_DOUBLE
using BoardScalar = double;
#elif EXO_BOARD_SCALAR_FIXED
using BoardScalar = exo::Q20;
#else
using BoardScalar = float;
#endif

}  // namespace exo::boards
