// SPDX-License-Identifier: MIT
// The control loops that exo_app_instances compiles once, under the firmware flags. A translation
// unit that includes this header uses those instead of instantiating its own (it must link
// exo_app_instances): the study, exo-fw and the fault matrix build about a third faster.
#pragma once

#include "exo/app/control_loop.hpp"
#include "exo/control/controller_instances.hpp"
#include "exo/core/fixed.hpp"

namespace exo::app {

extern template class ControlLoop<float>;
extern template class ControlLoop<double>;
extern template class ControlLoop<Q20>;

}  // namespace exo::app
