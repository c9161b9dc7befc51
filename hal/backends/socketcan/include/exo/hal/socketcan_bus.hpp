// SPDX-License-Identifier: MIT
// Linux SocketCAN backend: a raw CAN socket bound to one interface (vcan0, can0, ...), acceptance
// filters in the kernel (CAN_RAW_FILTER), error frames enabled (CAN_RAW_ERR_FILTER), receive
// timestamps from SO_TIMESTAMPNS (the kernel's arrival time, ns, on CLOCK_REALTIME: they order
// frames across buses), moved onto CLOCK_MONOTONIC, the loop clock's timeline, at each read, and
// receive deadlines on CLOCK_MONOTONIC (ppoll, ns resolution). Local loopback stays on: on vcan the
// other processes see our frames only through it. Receive reads ahead: one recvmmsg takes up to
// kReadAhead queued frames into a fixed buffer that later calls drain without a system call (a
// tick's replies and sensor frames arrive together; each system call is what the transport costs,
// above all under user-mode Linux).
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/can.hpp"

namespace exo::hal {

// The kernel's receive stamp (SO_TIMESTAMPNS, CLOCK_REALTIME) [ns] on CLOCK_MONOTONIC's timeline,
// where the loop's clock (HostClock) and so a command's send time live: shifted by
// `monotonic_minus_realtime_ns`, the two clocks' difference sampled at the read. The arrival time
// is kept (a stamp taken at the read would put a reply that waited in the queue across a command
// after that command). A wall-clock step between the arrival and the read moves the stamp by the
// step. 0 (no stamp) stays 0; a stamp before the monotonic origin reads 1 ns.
std::uint64_t KernelStampOnMonotonicNs(std::uint64_t realtime_ns,
                                       std::int64_t monotonic_minus_realtime_ns);
// CLOCK_MONOTONIC minus CLOCK_REALTIME now [ns]: the realtime read between two monotonic ones;
// one value per process, moved only when the wall clock steps (more than 50 us).
std::int64_t MonotonicMinusRealtimeNs();

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() = default;
  ~SocketCanBus();
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // kUnavailable: no such interface or no CAN support; kFailedPrecondition: already open.
  Status Open(const char* interface_name);
  void Close();
  bool is_open() const { return fd_ >= 0; }
  int native_handle() const { return fd_; }

  // Host-side batch read: the frames already read ahead, then whatever the kernel holds right now,
  // up to `capacity`, without waiting. Returns how many were written to `out` (0: none queued);
  // fewer than `capacity` means the kernel's queue was empty when it was read. Error frames are
  // counted and skipped as in Receive; the frames count as received.
  int TakeQueued(CanFrame* out, int capacity);

 private:
  Status DoSend(const CanFrame& frame) override;
  Status DoReceive(CanFrame* frame, std::uint64_t deadline_us) override;
  Status DoSetFilters(const CanFilter* filters, int count) override;

  // Takes what the kernel has queued (at most kReadAhead frames) into the read-ahead buffer.
  Status ReadAhead();

  static constexpr int kReadAhead = 16;
  int fd_ = -1;
  std::array<CanFrame, kReadAhead> ahead_{};
  int ahead_next_ = 0;
  int ahead_count_ = 0;
};

}  // namespace exo::hal
