// SPDX-License-Identifier: MIT
// The embedded backends compiled under the firmware flags (no exceptions, no RTTI, no heap) on
// every preset.
#include "exo/hal/bxcan_controller.hpp"
#include "exo/hal/loopback_can.hpp"
#include "exo/hal/mcu_can.hpp"

namespace exo::hal {

template class McuCanBus<16>;
template class BxCanController<bxcan::MmioBxCan>;

// Referenced so that the loopback medium's inline members are compiled here.
Status CompileLoopback(const CanFrame& frame);
Status CompileLoopback(const CanFrame& frame) {
  LoopbackMedium medium;
  LoopbackNode node(&medium);
  (void)medium.Attach(&node);
  return node.Send(frame);
}

}  // namespace exo::hal
