// SPDX-License-Identifier: MIT
// The STM32F405 core around the CAN transports: SysTick as the clock (the 168 MHz core clock,
// CLKSOURCE = 1; 24 bits, so it wraps every 0.1 s and its handler counts the wraps), PRIMASK as
// the mask, and a wait for an interrupt or a deadline. The wait polls the NVIC's pending bits
// (an interrupt stays pending under PRIMASK) and SysTick's, and the clock, instead of sleeping
// in WFI: the part's timers could end a WFI at the deadline, but QEMU's netduinoplus2 models
// TIM2-5 at a 1 GHz input clock unlike the silicon's 84 MHz, and a pending SysTick wrap must be
// served within 0.1 s or the clock loses it. The time spent waiting is kept, so that a tick's
// work can be told from its waiting for the bus.
#pragma once

#include <cstdint>

#include "exo/boards/interrupt_mask.hpp"
#include "exo/boards/systick_clock.hpp"
#include "exo/hal/bxcan_controller.hpp"
#include "exo/hal/clock.hpp"
#include "exo/target/cycle_counter.hpp"

namespace exo::boards {

using Stm32SysTickClock = SysTickClock<168>;  // SYSCLK 168 MHz

struct Stm32Core {
  static std::uint32_t Mask() { return MaskInterrupts(); }
  static void Restore(std::uint32_t previous) { RestoreInterrupts(previous); }
  // Called masked: returns once an enabled interrupt is pending, or at the deadline [us].
  static void Wait(std::uint64_t deadline_us) {
    const std::uint64_t before = target::CycleCounter::Ticks();
    const std::uint64_t deadline = deadline_us * Stm32SysTickClock::kCountsPerMicrosecond;
    std::uint64_t now = before;
    while (now < deadline && !InterruptPending()) now = target::CycleCounter::Ticks();
    slept_ticks_ += now - before;
  }
  static std::uint64_t slept_ticks() { return slept_ticks_; }  // [SysTick counts] since reset

 private:
  static bool InterruptPending() {
    const auto* iser = reinterpret_cast<volatile const std::uint32_t*>(0xE000E100U);
    const auto* ispr = reinterpret_cast<volatile const std::uint32_t*>(0xE000E200U);
    const auto* icsr = reinterpret_cast<volatile const std::uint32_t*>(0xE000ED04U);
    constexpr std::uint32_t kPendStSet = 1U << 26;
    return ((iser[0] & ispr[0]) | (iser[1] & ispr[1]) | (iser[2] & ispr[2])) != 0U ||
           (*icsr & kPendStSet) != 0U;
  }
  inline static std::uint64_t slept_ticks_ = 0;
};

// The same core for the bxCAN driver (exo/hal/bxcan_controller.hpp).
class Stm32BxCanPlatform final : public hal::BxCanPlatform {
 public:
  explicit Stm32BxCanPlatform(hal::Clock* clock) : clock_(clock) {}
  std::uint32_t MaskInterrupts() override { return Stm32Core::Mask(); }
  void UnmaskInterrupts(std::uint32_t previous) override { Stm32Core::Restore(previous); }
  void WaitForInterrupt(std::uint64_t deadline_us) override { Stm32Core::Wait(deadline_us); }
  std::uint64_t NowMicros() override { return clock_->NowMicros(); }
  void Relax() override {}

 private:
  hal::Clock* clock_;
};

}  // namespace exo::boards
