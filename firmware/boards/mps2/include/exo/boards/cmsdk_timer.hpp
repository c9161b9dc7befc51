// SPDX-License-Identifier: MIT
// The CMSDK APB timer of the MPS2 boards (Arm DDI 0479C, section 4.4) as a one-shot wake-up: a
// 32-bit down counter at the 25 MHz peripheral clock that raises its interrupt when it reaches
// zero. Timer 0 sits at 0x40000000 on IRQ 8, timer 1 at 0x40001000 on IRQ 9.
#pragma once

#include <cstdint>

namespace exo::boards {

class CmsdkTimer {
 public:
  static constexpr std::uintptr_t kTimer0Base = 0x40000000;
  static constexpr int kTimer0Irq = 8;

  explicit constexpr CmsdkTimer(std::uintptr_t base) : base_(base) {}

  // The interrupt in `counts` periods of the peripheral clock (counts >= 1).
  void ArmOneShot(std::uint32_t counts) {
    Register(kCtrl) = 0;
    Register(kIntClear) = 1;
    Register(kReload) = counts;
    Register(kValue) = counts;
    Register(kCtrl) = kEnable | kInterruptEnable;
  }
  // Stops the counter and clears its interrupt (the handler, or the waker once it is awake).
  void Disarm() {
    Register(kCtrl) = 0;
    Register(kIntClear) = 1;
  }

 private:
  static constexpr std::uintptr_t kCtrl = 0x00;
  static constexpr std::uintptr_t kValue = 0x04;
  static constexpr std::uintptr_t kReload = 0x08;
  static constexpr std::uintptr_t kIntClear = 0x0C;
  static constexpr std::uint32_t kEnable = 1U << 0;
  static constexpr std::uint32_t kInterruptEnable = 1U << 3;

  volatile std::uint32_t& Register(std::uintptr_t offset) const {
    return *reinterpret_cast<volatile std::uint32_t*>(base_ + offset);
  }

  std::uintptr_t base_;
};

}  // namespace exo::boards
