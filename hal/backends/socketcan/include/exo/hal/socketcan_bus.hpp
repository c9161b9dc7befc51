// SPDX-License-Identifier: MIT
// Linux SocketCAN backend: a raw CAN socket bound to one interface (vcan0, can0, ...), acceptance
// filters in the kernel (CAN_RAW_FILTER), error frames enabled (CAN_RAW_ERR_FILTER), receive
// timestamps from SO_TIMESTAMPNS (wall clock, ns: they order frames across buses), and receive deadlines on CLOCK_MONOTONIC (ppoll, ns resolution).
// Local loopback stays on: on vcan the other processes see our frames only through it.
#pragma once

#include <cstdint>

#include "exo/hal/can.hpp"

namespace exo::hal {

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

 private:
  Status DoSend(const CanFrame& frame) override;
  Status DoReceive(CanFrame* frame, std::uint64_t deadline_us) override;
  Status DoSetFilters(const CanFilter* filters, int count) override;

  int fd_ = -1;
};

}  // namespace exo::hal
