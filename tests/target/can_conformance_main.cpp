// SPDX-License-Identifier: MIT
// The CAN bus contract (tests/unit/hal/can_conformance.hpp) on the MCU backend, built with the
// firmware's flags and run in QEMU: the simulated peripheral stands in for the chip's CAN.
#include "exo/hal/testing/can_conformance.hpp"
#include "exo/hal/testing/fake_can_controller.hpp"
#include "target_check.hpp"

int main() {
  static exo::hal::testing::McuHarness harness;
  exo::hal::conformance::RunAll(harness, [](bool passed, const char* what, int line) {
    exo::test::CheckTrue("exo/hal/testing/can_conformance.hpp", line, what, passed);
  });
  return exo::test::Finish("can-conformance (MCU backend)");
}
