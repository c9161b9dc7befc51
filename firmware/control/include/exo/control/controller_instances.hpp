// SPDX-License-Identifier: MIT
// The controllers that exo_control_instances compiles once, under the firmware flags. A
// translation unit that includes this header uses those instead of instantiating its own (it must
// link exo_control_instances).
#pragma once

#include "exo/control/controller.hpp"
#include "exo/core/fixed.hpp"

namespace exo::control {

extern template class Controller<float, 5>;
extern template class Controller<double, 5>;
extern template class Controller<float, 5, 10>;
extern template class Controller<Q20, 5>;

}  // namespace exo::control
