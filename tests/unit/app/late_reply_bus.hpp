// SPDX-License-Identifier: MIT
// The firmware's side of a bus on which one actuator answers a tick late, as an asynchronous bus
// (vcan, SLCAN, CAN) can deliver it and the in-memory medium never does: it sits between the
// firmware and the bus it wraps, holds the actuator's replies, and releases each at the worst
// instant, right after the next tick's frame to that actuator has been sent (after the round's
// read of what the bus held), stamped on arrival, so that neither the read before the round nor
// the stamp check can tell it from that frame's answer (MIT replies carry no sequence number). A
// reply whose actuator is sent nothing in the next tick arrives at the end of that tick, before
// the following SYNC. kTwoLate holds each reply a tick longer: released right after the frame
// to the actuator two ticks on (the band the firmware's quiet tick leaves, docs/safety.md).
// kLoseOne instead loses the actuator's first reply once armed, for the healthy case; kSilent
// loses every reply once armed. Armed from
// the `from_sync`-th SYNC the firmware sends on this bus on (tick k carries the (k + 1)-th). The
// wrapped bus must deliver synchronously (the in-memory medium).
#pragma once

#include <cstdint>
#include <deque>
#include <map>

#include "exo/drivers/mit_actuator.hpp"
#include "exo/drivers/sync_frame.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::testing {

class LateReplyBus final : public hal::CanBus {
 public:
  enum class Mode : std::uint8_t { kLate, kTwoLate, kLoseOne, kSilent };

  LateReplyBus(hal::CanBus* inner, int bus, const drivers::MitActuator& actuator, hal::Clock* clock,
               Mode mode, std::uint32_t from_sync)
      : inner_(inner),
        bus_(bus),
        actuator_(actuator),
        clock_(clock),
        mode_(mode),
        lateness_(mode == Mode::kTwoLate ? 2U : 1U),
        from_sync_(from_sync) {}

  // Frames the firmware sent to the actuator while the firmware's n-th SYNC was the last one.
  int frames_to_actuator(std::uint32_t sync) const {
    const auto it = frames_to_actuator_.find(sync);
    return it == frames_to_actuator_.end() ? 0 : it->second;
  }
  std::uint32_t held() const { return held_total_; }  // replies held back
  std::uint32_t lost() const { return lost_ ? 1U : 0U; }

 private:
  struct Held {
    hal::CanFrame frame;
    std::uint32_t sync;  // the SYNC count when it arrived
  };

  Status DoSend(const hal::CanFrame& frame) override {
    const bool sync = frame.id == drivers::kSyncId;
    if (sync) {
      ++syncs_;
      // Nothing was sent to it in the last tick.
      ReleaseDue(syncs_ >= lateness_ + 1 ? syncs_ - lateness_ - 1 : 0, syncs_ >= lateness_ + 1);
    }
    const Status status = inner_->Send(frame);
    Pump();  // what the peers answered at once
    if (!sync && frame.id == actuator_.can_id && !frame.extended) {
      ++frames_to_actuator_[syncs_];
      // The answers of `lateness_` ticks ago, after this frame.
      ReleaseDue(syncs_ >= lateness_ ? syncs_ - lateness_ : 0, syncs_ >= lateness_);
    }
    return status;
  }

  Status DoReceive(hal::CanFrame* frame, std::uint64_t /*deadline_us*/) override {
    Pump();
    if (out_.empty()) {
      return Status::kTimeout;  // the in-memory medium: nothing else can arrive
    }
    *frame = out_.front();
    out_.pop_front();
    return Status::kOk;
  }

  // Takes what the wrapped (synchronous) bus holds as it arrives: the actuator's replies are held
  // with the SYNC count of their arrival, whenever the firmware reads, the rest passes in order.
  void Pump() {
    hal::CanFrame f;
    for (int guard = 0; guard < 64 && inner_->Receive(&f, 0) == Status::kOk; ++guard) {
      if (!actuator_.Owns(bus_, f) || syncs_ < from_sync_) {
        out_.push_back(f);
      } else if (mode_ == Mode::kSilent) {
        lost_ = true;
      } else if (mode_ == Mode::kLoseOne) {
        if (lost_) out_.push_back(f);
        lost_ = true;
      } else {
        held_.push_back({f, syncs_});
        ++held_total_;
      }
    }
  }

  Status DoSetFilters(const hal::CanFilter* filters, int count) override {
    return inner_->SetFilters(filters, count);
  }
  Status DoFlush(std::uint64_t deadline_us) override { return inner_->Flush(deadline_us); }
  Status DoRequestRecovery() override { return inner_->RequestRecovery(); }

  // Moves the replies held since SYNC `sync` (or earlier) to the receive side, stamped now.
  void ReleaseDue(std::uint32_t sync, bool any) {
    while (any && !held_.empty() && held_.front().sync <= sync) {
      hal::CanFrame f = held_.front().frame;
      f.timestamp_ns = clock_->NowMicros() * 1000U;
      out_.push_back(f);
      held_.pop_front();
    }
  }

  hal::CanBus* inner_;
  int bus_;
  drivers::MitActuator actuator_;
  hal::Clock* clock_;
  Mode mode_;
  std::uint32_t lateness_;  // [ticks]
  std::uint32_t from_sync_;
  std::uint32_t syncs_ = 0;
  std::deque<Held> held_;
  std::deque<hal::CanFrame> out_;  // what the firmware reads next, in arrival order
  std::map<std::uint32_t, int> frames_to_actuator_;
  std::uint32_t held_total_ = 0;
  bool lost_ = false;
};

}  // namespace exo::testing
