// SPDX-License-Identifier: MIT
// The host end of the serial CAN transport: SLCAN lines (slcan_codec.hpp) over a stream socket,
// the byte stream that QEMU connects a board's UART to (`-chardev socket,path=P,server=off`), or
// that `slcand` reads from a pty. The bus listens on a unix socket, accepts one peer and then
// reads and writes lines; frames are stamped with their receive time (CLOCK_MONOTONIC, ns).
// Malformed lines are counted and dropped. The peer hanging up is reported by peer_closed().
// A serial line has no acceptance filters in the kernel: the filters are applied here.
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/can.hpp"
#include "exo/hal/slcan_codec.hpp"

namespace exo::hal {

class SlcanSocketBus final : public CanBus {
 public:
  SlcanSocketBus() = default;
  ~SlcanSocketBus();
  SlcanSocketBus(const SlcanSocketBus&) = delete;
  SlcanSocketBus& operator=(const SlcanSocketBus&) = delete;

  // Binds and listens on the unix socket `path` (a stale socket file there is replaced).
  // kUnavailable: the path cannot be bound; kFailedPrecondition: already listening.
  Status Listen(const char* path);
  // Waits up to timeout_ms for the peer to connect. kTimeout: nobody came.
  Status Accept(int timeout_ms);
  void Close();
  bool connected() const { return fd_ >= 0; }
  int native_handle() const { return fd_; }
  bool peer_closed() const { return peer_closed_; }
  std::uint32_t malformed_lines() const { return decoder_.malformed(); }

  // As SocketCanBus::TakeQueued: the frames whose lines have arrived, up to `capacity`, without
  // waiting; fewer than `capacity` means nothing more was readable.
  int TakeQueued(CanFrame* out, int capacity);

 private:
  Status DoSend(const CanFrame& frame) override;
  Status DoReceive(CanFrame* frame, std::uint64_t deadline_us) override;
  Status DoSetFilters(const CanFilter* filters, int count) override;

  // Reads what the socket holds (without waiting) and decodes it into the frame queue.
  void ReadAvailable();
  // Up to `capacity` frames from the queue, after reading what has arrived (not counted).
  int Dequeue(CanFrame* out, int capacity);

  static constexpr int kQueue = 64;
  int listen_fd_ = -1;
  int fd_ = -1;
  bool peer_closed_ = false;
  std::array<char, 108> path_{};  // sun_path's size
  SlcanDecoder decoder_;
  std::array<CanFrame, kQueue> queue_{};
  int queue_head_ = 0;
  int queue_count_ = 0;
  std::array<CanFilter, kMaxFilters> filters_{};
  int filter_count_ = 0;
};

}  // namespace exo::hal
