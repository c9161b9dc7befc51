// SPDX-License-Identifier: MIT
// The two CAN buses of the STM32F405 image, chosen at build time (EXO_STM32F405_CAN):
//   bxcan  CAN1 (bus 0: PB8 RX, PB9 TX) and CAN2 (bus 1: PB12 RX, PB13 TX), AF9, to a 3.3 V
//          transceiver each (SN65HVD230 or similar), through the bxCAN driver at 1 Mbit/s.
//   slcan  SLCAN over USART1 (bus 0: PA9 TX, PA10 RX) and USART2 (bus 1: PA2 TX, PA3 RX), AF7,
//          2 Mbaud: what QEMU's netduinoplus2 can carry (it models no CAN cell), and a board
//          wired to a host's serial ports.
// Each links class owns the controllers and the MCU backends and dispatches the interrupts.
#pragma once

#include <array>
#include <cstdint>

#include "exo/boards/interrupt_mask.hpp"
#include "exo/boards/stm32_clock.hpp"
#include "exo/boards/stm32_core.hpp"
#include "exo/boards/stm32_usart.hpp"
#include "exo/drivers/bus_layout.hpp"
#include "exo/hal/bxcan_controller.hpp"
#include "exo/hal/mcu_can.hpp"
#include "exo/hal/slcan_controller.hpp"

namespace exo::boards {

// Clocks to the ports and cells, and the pins to their alternate functions (GPIO is not
// modelled by QEMU: the writes are dropped there).
void ConfigurePins();

// The stop frames of one bus by polling (the fault handler's path): bounded by `spin_limit`
// polls a byte or a mailbox; returns the frames not sent.
int PollStopFrames(int bus, const hal::CanFrame* frames, int count, int spin_limit);

#if EXO_STM32F405_BXCAN
inline constexpr hal::bxcan::BitTiming kCanTiming = hal::bxcan::ComputeBitTiming(kApb1Hz, 1000000);
static_assert(kCanTiming.valid() && kCanTiming.Btr() == 0x001A0002,
              "1 Mbit/s from APB1 42 MHz: prescaler 3, 14 quanta, sample point 85.7 %");

class Stm32Links {
 public:
  using Bus = hal::McuCanBus<16>;
  using Controller = hal::BxCanController<hal::bxcan::MmioBxCan>;
  static constexpr const char* kName = "bxCAN (CAN1, CAN2)";

  explicit Stm32Links(hal::Clock* clock)
      : platform_(clock),
        controllers_{
            Controller(&cells_[0], &cells_[0], &platform_, {kCanTiming.Btr(), 0, 14, true}),
            Controller(&cells_[1], &cells_[0], &platform_, {kCanTiming.Btr(), 14, 14, false})},
        buses_{Bus(&controllers_[0], clock), Bus(&controllers_[1], clock)} {}

  // CAN1 first: it owns the filter block (and CAN2 needs CAN1's clock).
  Status Start() {
    for (int b = 0; b < drivers::kMaxBuses; ++b) {
      controllers_[b].Attach(&buses_[b]);
      const Status status = controllers_[b].Start();
      if (status != Status::kOk) return status;
      for (int v = 0; v < 4; ++v) EnableIrq(kIrq[b][v]);
    }
    return Status::kOk;
  }
  void OnIrq(int bus, int vector) {
    Controller& c = controllers_[bus];
    if (vector == 0) c.OnTxIsr();
    if (vector == 1) c.OnRxIsr(0);
    if (vector == 2) c.OnRxIsr(1);
    if (vector == 3) c.OnSceIsr();
    interrupts_ = interrupts_ + 1U;
  }
  Bus& bus(int b) { return buses_[b]; }
  const Bus& bus(int b) const { return buses_[b]; }
  std::uint32_t malformed(int) const { return 0; }
  std::uint32_t interrupts() const { return interrupts_; }
  const Controller& controller(int b) const { return controllers_[b]; }

 private:
  static constexpr int kIrq[2][4] = {{19, 20, 21, 22}, {63, 64, 65, 66}};
  std::array<hal::bxcan::MmioBxCan, 2> cells_{hal::bxcan::MmioBxCan(hal::bxcan::kCan1Base),
                                              hal::bxcan::MmioBxCan(hal::bxcan::kCan2Base)};
  Stm32BxCanPlatform platform_;
  std::array<Controller, 2> controllers_;
  std::array<Bus, 2> buses_;
  volatile std::uint32_t interrupts_ = 0;
};
#else
class Stm32Links {
 public:
  using Bus = hal::McuCanBus<16>;
  using Transport = hal::SlcanController<Stm32Usart, Stm32Core>;
  static constexpr const char* kName = "SLCAN (USART1, USART2)";

  explicit Stm32Links(hal::Clock* clock)
      : usarts_{Stm32Usart(Stm32Usart::BaseOf(0)), Stm32Usart(Stm32Usart::BaseOf(1))},
        transports_{Transport(&usarts_[0], clock), Transport(&usarts_[1], clock)},
        buses_{Bus(&transports_[0], clock), Bus(&transports_[1], clock)} {}

  Status Start() {
    for (int b = 0; b < drivers::kMaxBuses; ++b) {
      transports_[b].Attach(&buses_[b]);
      usarts_[b].Enable(Stm32Usart::Brr(Stm32Usart::ClockOf(b), Stm32Usart::kBaud));
      EnableIrq(Stm32Usart::IrqOf(b));
    }
    return Status::kOk;
  }
  // One line for both directions: the bytes received first, then the transmit register.
  void OnIrq(int bus, int /*vector*/) {
    if (usarts_[bus].RxPending()) transports_[bus].OnUartRxIsr();
    if (usarts_[bus].TxWanted()) transports_[bus].OnUartTxIsr();
    interrupts_ = interrupts_ + 1U;
  }
  Bus& bus(int b) { return buses_[b]; }
  const Bus& bus(int b) const { return buses_[b]; }
  std::uint32_t malformed(int b) const { return transports_[b].malformed_lines(); }
  std::uint32_t interrupts() const { return interrupts_; }

 private:
  std::array<Stm32Usart, 2> usarts_;
  std::array<Transport, 2> transports_;
  std::array<Bus, 2> buses_;
  volatile std::uint32_t interrupts_ = 0;
};
#endif

}  // namespace exo::boards
