// SPDX-License-Identifier: MIT
// A simulated CAN peripheral for the MCU backend: two controllers wired to each other, hardware
// acceptance filters applied on delivery, the receive interrupt raised in the sender's call, and
// the wait for an interrupt advancing a virtual clock. Heap-free: it runs in QEMU too.
#pragma once

#include <array>

#include "exo/hal/clock.hpp"
#include "exo/hal/mcu_can.hpp"

namespace exo::hal::testing {

class FakeCanController final : public CanController {
 public:
  static constexpr std::uint64_t kWaitStepUs = 50;  // the board's tick interrupt period

  // `peer` is the node on the other end, `peer_controller` its peripheral (whose filters apply).
  void Wire(McuCanBus<16>* peer, const FakeCanController* peer_controller, VirtualClock* clock) {
    peer_ = peer;
    peer_controller_ = peer_controller;
    clock_ = clock;
  }
  void SetDown(bool down) { down_ = down; }
  bool Accepts(const CanFrame& frame) const {
    return FilterAccepts(filters_.data(), filter_count_, frame);
  }

  Status Transmit(const CanFrame& frame) override {
    if (down_) {
      return Status::kBusOff;
    }
    if (peer_controller_->Accepts(frame)) {
      CanFrame stamped = frame;
      stamped.timestamp_ns = clock_->NowMicros() * 1000U;
      peer_->OnReceiveIsr(stamped);
    }
    return Status::kOk;
  }
  Status ConfigureFilters(const CanFilter* filters, int count) override {
    for (int i = 0; i < count; ++i) filters_[i] = filters[i];
    filter_count_ = count;
    return Status::kOk;
  }
  void WaitForInterrupt() override { clock_->Advance(kWaitStepUs); }
  void RequestBusOffRecovery() override { recovery_requested_ = true; }
  bool recovery_requested() const { return recovery_requested_; }

 private:
  McuCanBus<16>* peer_ = nullptr;
  const FakeCanController* peer_controller_ = nullptr;
  VirtualClock* clock_ = nullptr;
  std::array<CanFilter, CanBus::kMaxFilters> filters_{};
  int filter_count_ = 0;
  bool down_ = false;
  bool recovery_requested_ = false;
};

// Two MCU-backend nodes over the simulated peripheral, in the conformance suite's harness shape.
class McuHarness {
 public:
  static constexpr bool kWaitsForDeadline = true;
  static constexpr bool kCountsFilteredFrames = false;  // the hardware filters: nothing to count

  McuHarness() {
    controller_a_.Wire(&b_, &controller_b_, &clock_);
    controller_b_.Wire(&a_, &controller_a_, &clock_);
  }
  CanBus& sender() { return a_; }
  CanBus& receiver() { return b_; }
  std::uint64_t NowMicros() { return clock_.NowMicros(); }
  void SetBusDown(bool down) {
    controller_a_.SetDown(down);
    controller_b_.SetDown(down);
    if (down) {
      a_.OnBusOffIsr();
      b_.OnBusOffIsr();
    } else {
      a_.OnBusRecoveredIsr();
      b_.OnBusRecoveredIsr();
    }
  }
  McuCanBus<16>& node_a() { return a_; }
  McuCanBus<16>& node_b() { return b_; }
  FakeCanController& controller_a() { return controller_a_; }

 private:
  VirtualClock clock_;
  FakeCanController controller_a_, controller_b_;
  McuCanBus<16> a_{&controller_a_, &clock_};
  McuCanBus<16> b_{&controller_b_, &clock_};
};

}  // namespace exo::hal::testing
