// SPDX-License-Identifier: MIT
// The application instantiated under the firmware flags on every preset (no exceptions, no RTTI,
// no heap): what the MCU image runs.
#include "exo/app/control_loop_instances.hpp"

namespace exo::app {

template class ControlLoop<float>;
template class ControlLoop<double>;
template class ControlLoop<Q20>;

}  // namespace exo::app
