// SPDX-License-Identifier: MIT
// The MPS2 firmware image: the composition root (mps2_firmware.hpp) as the board ships it. QEMU
// 7.2 emulates no CAN controller on these boards, so the buses here end at a transmitter with
// nothing behind it: the image boots, polls for its actuators every tick, and when none answers
// within the supervisor's wait it must reach the safe state (devices-timeout) and keep sending the
// safe stop. It prints its last tick report and exits 0 only if that happened in time.
#include <cstdint>

#include "exo/boards/interrupt_mask.hpp"
#include "exo/boards/mps2_firmware.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"

namespace {

// A CAN peripheral whose transceiver is not connected: every frame is taken and none comes back.
class UnconnectedCan final : public exo::hal::CanController {
 public:
  exo::Status Transmit(const exo::hal::CanFrame&) override {
    ++transmitted_;
    return exo::Status::kOk;
  }
  bool TransmitIdle() const override { return true; }  // the frame left: nobody acknowledged it
  exo::Status ConfigureFilters(const exo::hal::CanFilter*, int) override {
    return exo::Status::kOk;
  }
  std::uint32_t MaskInterrupts() override { return exo::boards::MaskInterrupts(); }
  void UnmaskInterrupts(std::uint32_t previous) override {
    exo::boards::RestoreInterrupts(previous);
  }
  // Nothing will interrupt: return and let the bus poll its deadline on the clock.
  void WaitForInterrupt() override {}
  void RequestBusOffRecovery() override {}
  std::uint32_t transmitted() const { return transmitted_; }

 private:
  std::uint32_t transmitted_ = 0;
};

UnconnectedCan g_can0;
UnconnectedCan g_can1;
exo::boards::Mps2Firmware g_firmware(&g_can0, &g_can1);

}  // namespace

int main() {
  exo::target::CycleCounter::Start();
  if (g_firmware.Configure() != exo::Status::kOk) {
    exo::target::Print("firmware: configuration refused\n");
    exo::target::Exit(1);
  }
  auto& loop = g_firmware.loop();
  loop.Start();
  const int allowed_ticks = loop.config().device.limits.wait_devices_ticks + 1;
  exo::app::TickReport report;
  int tick = 0;
  for (; tick < allowed_ticks + 10 && report.state != exo::app::SupervisorState::kFault; ++tick) {
    report = g_firmware.TickAndWait(g_firmware.clock().NowMicros());
  }
  exo::target::Print("firmware: tick ");
  exo::target::PrintInt(report.tick);
  exo::target::Print(" state ");
  exo::target::Print(exo::app::SupervisorStateName(report.state));
  exo::target::Print(" cause ");
  exo::target::Print(exo::app::FaultCauseName(report.cause));
  exo::target::Print(" safe-stop ");
  exo::target::PrintInt(report.safe_stop_sent ? 1 : 0);
  exo::target::Print(" frames ");
  exo::target::PrintInt(g_can0.transmitted());
  exo::target::Print(" / ");
  exo::target::PrintInt(g_can1.transmitted());
  exo::target::Print("\n");
  const bool safe = report.state == exo::app::SupervisorState::kFault &&
                    report.cause == exo::app::FaultCause::kDevicesTimeout &&
                    report.safe_stop_sent && tick <= allowed_ticks;
  exo::target::Print(safe ? "firmware: safe state reached\n"
                          : "firmware: safe state NOT reached\n");
  return safe ? 0 : 1;
}
