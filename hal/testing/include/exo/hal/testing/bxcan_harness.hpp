// SPDX-License-Identifier: MIT
// The bxCAN driver (exo/hal/bxcan_controller.hpp) on register models (bxcan_model.hpp) joined by
// a wire (bxcan_wire.hpp): a node is a cell, the core around it (its interrupt mask, the four
// CAN vectors at one priority, a sleep that lasts to the next interrupt, the board's tick or the
// deadline's timer) and the MCU backend on top. BxCanHarness puts two nodes on one wire in the
// conformance suite's harness shape; a defect makes both nodes' drivers broken the same way.
#pragma once

#include <cstdint>

#include "exo/hal/bxcan_controller.hpp"
#include "exo/hal/testing/bxcan_wire.hpp"

namespace exo::hal::testing {

inline constexpr bxcan::BitTiming kModelTiming = bxcan::ComputeBitTiming(42000000, 1000000);

template <BxCanDefect kDefect = BxCanDefect::kNone>
class BxCanNode final : public BxCanPlatform {
 public:
  using Driver = BxCanController<BxCanModel, kDefect>;
  static constexpr std::uint64_t kTickUs = 1000;  // the board's SysTick
  static constexpr int kHandlerRounds = 64;       // an interrupt that its handler never clears

  BxCanNode(BxCanWire* wire, VirtualClock* clock, const BxCanConfig& config)
      : wire_(wire), clock_(clock), driver_(&model_, &model_, this, config) {
    driver_.Attach(&bus_);
    model_.SetOnChange(&BxCanNode::OnChange, this);
    wire_->Attach(&model_);
  }

  // The cell's time runs on whether or not this core waits: the loop's own sleeps move the clock
  // without the wire, which catches up whenever the core next masks or reads the clock.
  std::uint32_t MaskInterrupts() override {
    const std::uint32_t previous = masked_ ? 1U : 0U;
    masked_ = true;
    wire_->Run(clock_->NowMicros());
    return previous;
  }
  void UnmaskInterrupts(std::uint32_t previous) override {
    masked_ = previous != 0;
    RunHandlers();
  }
  // WFI with PRIMASK set: returns on a pending line; else the wire runs to the next tick or the
  // deadline, or until one of this node's lines rises.
  void WaitForInterrupt(std::uint64_t deadline_us) override {
    if (model_.AnyLine()) return;
    const std::uint64_t now_us = clock_->NowMicros();
    if (deadline_us <= now_us) return;
    const std::uint64_t until_us = deadline_us - now_us < kTickUs ? deadline_us : now_us + kTickUs;
    wire_->Run(until_us, [this] { return model_.AnyLine(); });
  }
  std::uint64_t NowMicros() override { return clock_->NowMicros(); }
  void Relax() override { wire_->Run(clock_->NowMicros() + 1); }

  BxCanModel& model() { return model_; }
  Driver& driver() { return driver_; }
  McuCanBus<16>& bus() { return bus_; }
  bool masked() const { return masked_; }
  std::uint32_t stuck_interrupts() const { return stuck_; }

 private:
  static void OnChange(void* self) { static_cast<BxCanNode*>(self)->RunHandlers(); }
  // The NVIC at one priority: none while masked or in a handler; the lowest vector first (TX 19,
  // RX0 20, RX1 21, SCE 22 on CAN1).
  void RunHandlers() {
    if (masked_ || in_handler_) return;
    in_handler_ = true;
    int round = 0;
    for (; round < kHandlerRounds && !masked_; ++round) {
      if (model_.TxLine()) {
        driver_.OnTxIsr();
      } else if (model_.RxLine(0)) {
        driver_.OnRxIsr(0);
      } else if (model_.RxLine(1)) {
        driver_.OnRxIsr(1);
      } else if (model_.SceLine()) {
        driver_.OnSceIsr();
      } else {
        break;
      }
    }
    stuck_ += round == kHandlerRounds ? 1U : 0U;
    in_handler_ = false;
  }

  BxCanWire* wire_;
  VirtualClock* clock_;
  BxCanModel model_;
  Driver driver_;
  McuCanBus<16> bus_{&driver_, clock_};
  bool masked_ = false;
  bool in_handler_ = false;
  std::uint32_t stuck_ = 0;
};

template <BxCanDefect kDefect = BxCanDefect::kNone>
class BxCanHarness {
 public:
  static constexpr bool kWaitsForDeadline = true;
  static constexpr bool kCountsFilteredFrames = false;  // the hardware filters
  using Node = BxCanNode<kDefect>;

  explicit BxCanHarness(VirtualClock* clock = nullptr)
      : clock_(clock != nullptr ? clock : &own_clock_) {
    started_ = a_.driver().Start() == Status::kOk && b_.driver().Start() == Status::kOk;
  }
  bool started() const { return started_; }
  CanBus& sender() { return a_.bus(); }
  CanBus& receiver() { return b_.bus(); }
  std::uint64_t NowMicros() { return clock_->NowMicros(); }
  // Down: the wire shorted and both cells past TEC 255 (what 32 failed attempts do; the short
  // alone takes a cell there only if it transmits). Back: the short gone, the recovery the loop
  // would request, and the 128 x 11 recessive bits run.
  void SetBusDown(bool down) {
    wire_.SetDominant(down);
    if (down) {
      a_.model().InjectBusOff();
      b_.model().InjectBusOff();
      a_.model().Notify();
      b_.model().Notify();
      return;
    }
    (void)a_.bus().RequestRecovery();
    (void)b_.bus().RequestRecovery();
    wire_.Run(clock_->NowMicros() + 2000);
  }
  Node& node_a() { return a_; }
  Node& node_b() { return b_; }
  BxCanWire& wire() { return wire_; }
  VirtualClock& clock() { return *clock_; }

 private:
  static constexpr BxCanConfig kConfig{kModelTiming.Btr(), 0, 14, true};
  VirtualClock own_clock_;
  VirtualClock* clock_;
  BxCanWire wire_{clock_};
  Node a_{&wire_, clock_, kConfig};
  Node b_{&wire_, clock_, kConfig};
  bool started_ = false;
};

}  // namespace exo::hal::testing
