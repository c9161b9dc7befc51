// SPDX-License-Identifier: MIT
// The MPS2 boards' composition root: the SysTick clock; two CAN buses on the MCU backend, each
// carried as SLCAN over a CMSDK UART (QEMU emulates no CAN controller on these boards: UART0 is
// bus 0, UART1 bus 1); and the control loop in the board's scalar (float on the Cortex-M4F,
// double on the M7, Q11.20 on the M3) with the production controller and the device's bus layout
// and limits. Everything is a member: the image's RAM is this object, in .bss. The image's
// interrupt handlers call OnUartReceive/OnUartTransmit. Configure arms the backstops' stop frames
// and starts the watchdog (backstops.hpp); every tick kicks it.
#pragma once

#include <array>
#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/boards/backstops.hpp"
#include "exo/boards/cmsdk_timer.hpp"
#include "exo/boards/cmsdk_uart.hpp"
#include "exo/boards/firmware_config.hpp"
#include "exo/boards/interrupt_mask.hpp"
#include "exo/boards/systick_clock.hpp"
#include "exo/hal/mcu_can.hpp"
#include "exo/hal/slcan_controller.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/target/cycle_counter.hpp"

namespace exo::boards {

// SysTick counts the FPGA images' 25 MHz processor clock.
using Mps2Clock = SysTickClock<25>;

// The core's mask and sleep for the SLCAN transport. Wait() arms timer 0 for the deadline before
// WFI, so that a reply that never comes ends the wait at its deadline; it keeps the SysTick counts
// spent asleep, so that a tick's work can be told from its waiting for the bus.
struct CortexMCore {
  static std::uint32_t Mask() { return MaskInterrupts(); }
  static void Restore(std::uint32_t previous) { RestoreInterrupts(previous); }
  static void Wait(std::uint64_t deadline_us) {
    const std::uint64_t before = target::CycleCounter::Ticks();
    const std::uint64_t deadline = deadline_us * Mps2Clock::kCountsPerMicrosecond;
    if (deadline <= before) return;
    const std::uint64_t counts = deadline - before;
    timer().ArmOneShot(counts > 0xFFFFFFFFU ? 0xFFFFFFFFU : static_cast<std::uint32_t>(counts));
    WaitForInterrupt();
    timer().Disarm();
    slept_ticks_ += target::CycleCounter::Ticks() - before;
  }
  static void OnTimerIrq() { timer().Disarm(); }
  static std::uint64_t slept_ticks() { return slept_ticks_; }  // [SysTick counts] since reset

 private:
  static CmsdkTimer timer() { return CmsdkTimer(CmsdkTimer::kTimer0Base); }
  inline static std::uint64_t slept_ticks_ = 0;
};

class Mps2Firmware : public FirmwareTicks<Mps2Firmware> {
 public:
  using Loop = FirmwareLoop;
  using Core = CortexMCore;
  using Transport = hal::SlcanController<CmsdkUart, CortexMCore>;
  using Bus = hal::McuCanBus<16>;

  Mps2Firmware()
      : uarts_{CmsdkUart(CmsdkUart::BaseOf(0)), CmsdkUart(CmsdkUart::BaseOf(1))},
        transports_{Transport(&uarts_[0], &clock_), Transport(&uarts_[1], &clock_)},
        buses_{Bus(&transports_[0], &clock_), Bus(&transports_[1], &clock_)},
        loop_({&buses_[0], &buses_[1]}, &clock_) {}

  // Configures the loop, then the transports, their filters and their interrupts; last the
  // backstops: from here a tick must end within the watchdog's timeout.
  Status Configure(const app::LoopConfig& config) {
    const Status status = loop_.Configure(config, kProductionController,
                                          model::MakeExoChain<double>().Cast<BoardScalar>(), {});
    if (status != Status::kOk) return status;
    ArmStopFrames(config.device.layout);
    for (int b = 0; b < app::kMaxBuses; ++b) {
      transports_[b].Attach(&buses_[b]);
      hal::CanFilter filters[drivers::BusLayout::kMaxReceiveFilters];
      const int count = config.device.layout.ReceiveFilters(b, filters);
      if (buses_[b].SetFilters(filters, count) != Status::kOk) return Status::kInvalidArgument;
      uarts_[b].Enable();
      EnableIrq(CmsdkUart::ReceiveIrq(b));
      EnableIrq(CmsdkUart::TransmitIrq(b));
    }
    EnableIrq(CmsdkTimer::kTimer0Irq);
    StartWatchdog(WatchdogTimeoutUs(config, kWatchdogMaxTimeoutUs));
    return Status::kOk;
  }

  // The UART interrupts of bus b; they are counted (one increment: timing each one would cost
  // more than many of them do).
  void OnUartReceive(int b) {
    uarts_[b].AcknowledgeRx();
    transports_[b].OnUartRxIsr();
    uart_interrupts_ = uart_interrupts_ + 1U;
  }
  void OnUartTransmit(int b) {
    uarts_[b].AcknowledgeTx();
    transports_[b].OnUartTxIsr();
    uart_interrupts_ = uart_interrupts_ + 1U;
  }
  std::uint32_t serial_interrupts() const { return uart_interrupts_; }  // since reset

  Loop& loop() { return loop_; }
  Mps2Clock& clock() { return clock_; }
  const Bus& bus(int b) const { return buses_[b]; }
  std::uint32_t malformed_lines(int b) const { return transports_[b].malformed_lines(); }

 private:
  Mps2Clock clock_;
  std::array<CmsdkUart, app::kMaxBuses> uarts_;
  std::array<Transport, app::kMaxBuses> transports_;
  std::array<Bus, app::kMaxBuses> buses_;
  Loop loop_;
  volatile std::uint32_t uart_interrupts_ = 0;  // written by the handlers only
};

}  // namespace exo::boards
