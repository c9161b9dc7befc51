// SPDX-License-Identifier: MIT
// Classic CAN bus interface. Public methods are non-virtual: they validate, count, and call the
// backend's private hooks (Pigweed's NVI pattern). No heap, no exceptions; every method returns a
// Status. Backends: SocketCAN (hal/backends/socketcan), in-memory loopback
// (hal/backends/loopback), and the MCU driver behind the same hooks.
//
// Status codes:
//   Send     kOk queued; kInvalidArgument DLC > 8 or an ID outside 11/29 bits; kUnavailable the TX
//            queue is full (retry later); kBusOff the controller is off the bus.
//   Receive  kOk a frame that passed the filters; kTimeout the absolute deadline passed;
//            kBusOff; kMalformed a frame arrived that the backend could not represent (counted).
//   SetFilters kOk; kCapacityExceeded more than kMaxFilters; kInvalidArgument a bad ID or mask.
//   Flush    kOk every frame Send accepted has left the controller; kTimeout the absolute
//            deadline passed first; kBusOff.
//   RequestRecovery kOk bus-off recovery started (or the backend recovers by itself).
#pragma once

#include <array>
#include <cstdint>

#include "exo/status.hpp"

namespace exo::hal {

inline constexpr std::uint32_t kStandardIdMask = 0x7FF;
inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFF;

struct CanFrame {
  std::uint32_t id = 0;
  std::uint8_t dlc = 0;  // 0..8
  bool extended = false;
  bool remote = false;
  std::array<std::uint8_t, 8> data{};
  std::uint64_t timestamp_ns = 0;  // receive time on the backend's clock (SocketCAN: kernel stamp)
};

// Passes when (frame.id & mask) == (id & mask) and the ID kinds agree.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

struct CanCounters {
  std::uint32_t tx_frames = 0;
  std::uint32_t tx_rejected = 0;  // invalid frames refused by Send
  std::uint32_t tx_overruns = 0;  // TX queue full
  std::uint32_t tx_dropped = 0;   // accepted but never sent: queued when the bus went off
  std::uint32_t rx_frames = 0;    // delivered by Receive
  std::uint32_t rx_filtered = 0;  // dropped by the acceptance filters (software backends)
  std::uint32_t rx_overruns = 0;  // RX queue full, frame lost
  std::uint32_t rx_malformed = 0;
  std::uint32_t error_frames = 0;
  std::uint32_t recovery_requests = 0;
  bool bus_off = false;
};

inline bool FilterAccepts(const CanFilter* filters, int count, const CanFrame& frame) {
  if (count == 0) {
    return true;
  }
  for (int i = 0; i < count; ++i) {
    const CanFilter& f = filters[i];
    if (f.extended == frame.extended && (frame.id & f.mask) == (f.id & f.mask)) {
      return true;
    }
  }
  return false;
}

class CanBus {
 public:
  static constexpr int kMaxFilters = 8;

  Status Send(const CanFrame& frame) {
    const std::uint32_t limit = frame.extended ? kExtendedIdMask : kStandardIdMask;
    if (frame.dlc > 8 || frame.id > limit) {
      ++counters_.tx_rejected;
      return Status::kInvalidArgument;
    }
    const Status status = DoSend(frame);
    if (status == Status::kOk) {
      ++counters_.tx_frames;
    } else if (status == Status::kUnavailable) {
      ++counters_.tx_overruns;
    } else if (status == Status::kBusOff) {
      counters_.bus_off = true;
    }
    return status;
  }

  // Blocks until a frame arrives or the absolute deadline [us, backend clock] passes.
  Status Receive(CanFrame* frame, std::uint64_t deadline_us) {
    const Status status = DoReceive(frame, deadline_us);
    if (status == Status::kOk) {
      ++counters_.rx_frames;
    } else if (status == Status::kMalformed) {
      ++counters_.rx_malformed;
    } else if (status == Status::kBusOff) {
      counters_.bus_off = true;
    }
    return status;
  }

  // Waits until the frames Send accepted are on the wire (a backend with a software transmit
  // queue drains it from the transmit-complete interrupt): what must leave before the caller
  // stops talking, as the safe stop's frames. Deadline [us, backend clock].
  Status Flush(std::uint64_t deadline_us) {
    const Status status = DoFlush(deadline_us);
    if (status == Status::kBusOff) {
      counters_.bus_off = true;
    }
    return status;
  }

  // Starts the controller's recovery from bus-off (ISO 11898-1: 128 x 11 recessive bits).
  Status RequestRecovery() {
    ++counters_.recovery_requests;
    return DoRequestRecovery();
  }

  // Acceptance filters; count = 0 accepts everything.
  Status SetFilters(const CanFilter* filters, int count) {
    if (count < 0 || count > kMaxFilters) {
      return Status::kCapacityExceeded;
    }
    for (int i = 0; i < count; ++i) {
      const std::uint32_t limit = filters[i].extended ? kExtendedIdMask : kStandardIdMask;
      if (filters[i].id > limit || filters[i].mask > limit) {
        return Status::kInvalidArgument;
      }
    }
    return DoSetFilters(filters, count);
  }

  const CanCounters& counters() const { return counters_; }

 protected:
  ~CanBus() = default;  // never deleted through the interface: no deleting destructor, no heap
  CanCounters& mutable_counters() { return counters_; }

 private:
  virtual Status DoSend(const CanFrame& frame) = 0;
  virtual Status DoReceive(CanFrame* frame, std::uint64_t deadline_us) = 0;
  virtual Status DoSetFilters(const CanFilter* filters, int count) = 0;
  // Backends whose Send hands the frame to a queue that empties by itself (the kernel's, the
  // loopback's synchronous delivery) have nothing to wait for or to restart: SocketCAN recovers
  // through the interface's restart-ms.
  virtual Status DoFlush(std::uint64_t /*deadline_us*/) { return Status::kOk; }
  virtual Status DoRequestRecovery() { return Status::kOk; }

  CanCounters counters_{};
};

}  // namespace exo::hal
