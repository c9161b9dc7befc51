// SPDX-License-Identifier: MIT
// The CMSDK APB watchdog of the MPS2 boards (Arm DDI 0479C, section 4.6; QEMU models it on
// AN385, AN386 and AN500 at 0x40008000, clocked at the 25 MHz system clock, its interrupt wired
// to the NMI): a 32-bit down counter reloaded from LOAD by every kick. The first time it reaches
// zero it raises the interrupt (the NMI) and reloads; the second time, the interrupt still set,
// it resets the system. Every register but LOCK ignores writes while it is locked, so a stray
// write cannot stop it; a kick unlocks, reloads and locks again.
#pragma once

#include <cstdint>

namespace exo::boards {

class CmsdkWatchdog {
 public:
  static constexpr std::uintptr_t kBase = 0x40008000;
  static constexpr std::uint32_t kCountsPerMicrosecond = 25;  // WDOGCLK: the system clock

  // Starts counting: the NMI `timeout_us` after the last kick, the reset as long again after it
  // (the NMI's handler resets the core itself once the stop frames are out). timeout_us is at
  // most 171 s (32 bits of counts).
  void Start(std::uint32_t timeout_us) {
    const std::uint64_t counts = static_cast<std::uint64_t>(timeout_us) * kCountsPerMicrosecond;
    Unlock();
    Register(kLoad) = counts > 0xFFFFFFFFU ? 0xFFFFFFFFU : static_cast<std::uint32_t>(counts);
    Register(kIntClear) = 1;
    Register(kControl) = kInterruptEnable | kResetEnable;
    Lock();
  }
  // Reloads the counter from LOAD and clears the interrupt.
  void Kick() {
    Unlock();
    Register(kIntClear) = 1;
    Lock();
  }
  bool Running() const { return (Register(kControl) & kInterruptEnable) != 0U; }

 private:
  static constexpr std::uintptr_t kLoad = 0x000;
  static constexpr std::uintptr_t kControl = 0x008;
  static constexpr std::uintptr_t kIntClear = 0x00C;
  static constexpr std::uintptr_t kLock = 0xC00;
  static constexpr std::uint32_t kInterruptEnable = 1U << 0;  // also enables the counter
  static constexpr std::uint32_t kResetEnable = 1U << 1;
  static constexpr std::uint32_t kUnlockKey = 0x1ACCE551U;

  void Unlock() { Register(kLock) = kUnlockKey; }
  void Lock() { Register(kLock) = 0; }  // any value but the key locks

  static volatile std::uint32_t& Register(std::uintptr_t offset) {
    return *reinterpret_cast<volatile std::uint32_t*>(kBase + offset);
  }
};

}  // namespace exo::boards
