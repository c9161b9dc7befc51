// SPDX-License-Identifier: MIT
#include "exo/hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "exo/hal/host_clock.hpp"

namespace exo::hal {

SocketCanBus::~SocketCanBus() { Close(); }

void SocketCanBus::Close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

Status SocketCanBus::Open(const char* interface_name) {
  if (fd_ >= 0) {
    return Status::kFailedPrecondition;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return Status::kUnavailable;
  }
  const unsigned index = if_nametoindex(interface_name);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  const can_err_mask_t errors = CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_CRTL | CAN_ERR_PROT |
                                CAN_ERR_TRX | CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                                CAN_ERR_RESTARTED;
  const int on = 1;
  if (index == 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
    ::close(fd);
    return Status::kUnavailable;
  }
  fd_ = fd;
  return Status::kOk;
}

Status SocketCanBus::DoSend(const CanFrame& frame) {
  if (fd_ < 0) {
    return Status::kFailedPrecondition;
  }
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.remote ? CAN_RTR_FLAG : 0U);
  raw.len = frame.dlc;
  std::memcpy(raw.data, frame.data.data(), 8);
  const ssize_t written = ::write(fd_, &raw, sizeof raw);
  if (written == static_cast<ssize_t>(sizeof raw)) {
    return Status::kOk;
  }
  if (errno == ENOBUFS || errno == EAGAIN) {
    return Status::kUnavailable;
  }
  return errno == ENETDOWN ? Status::kBusOff : Status::kUnavailable;
}

Status SocketCanBus::DoReceive(CanFrame* frame, std::uint64_t deadline_us) {
  if (fd_ < 0) {
    return Status::kFailedPrecondition;
  }
  for (;;) {
    const std::uint64_t now = MonotonicMicros();
    // Past the deadline the poll still looks once without waiting: a queued frame is not late.
    const std::uint64_t wait_us = deadline_us > now ? deadline_us - now : 0;
    timespec timeout{static_cast<time_t>(wait_us / 1000000ULL), static_cast<long>((wait_us % 1000000ULL) * 1000ULL)};
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::ppoll(&p, 1, &timeout, nullptr);
    if (ready == 0) {
      return Status::kTimeout;
    }
    if (ready < 0) {
      if (errno == EINTR) {
        continue;
      }
      return Status::kUnavailable;
    }
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
      return Status::kBusOff;  // the interface went down
    }
    can_frame raw{};
    char control[CMSG_SPACE(sizeof(timespec))];
    iovec io{&raw, sizeof raw};
    msghdr message{};
    message.msg_iov = &io;
    message.msg_iovlen = 1;
    message.msg_control = control;
    message.msg_controllen = sizeof control;
    const ssize_t got = ::recvmsg(fd_, &message, 0);
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) {
        continue;
      }
      return errno == ENETDOWN ? Status::kBusOff : Status::kUnavailable;
    }
    if (got != static_cast<ssize_t>(sizeof raw) || raw.len > 8) {
      return Status::kMalformed;
    }
    if ((raw.can_id & CAN_ERR_FLAG) != 0U) {
      ++mutable_counters().error_frames;
      if ((raw.can_id & CAN_ERR_BUSOFF) != 0U) {
        return Status::kBusOff;
      }
      continue;
    }
    frame->extended = (raw.can_id & CAN_EFF_FLAG) != 0U;
    frame->remote = (raw.can_id & CAN_RTR_FLAG) != 0U;
    frame->id = raw.can_id & (frame->extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    frame->dlc = raw.len;
    std::memcpy(frame->data.data(), raw.data, 8);
    frame->timestamp_ns = MonotonicMicros() * 1000ULL;
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec stamp{};
        std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
        frame->timestamp_ns = static_cast<std::uint64_t>(stamp.tv_sec) * 1000000000ULL +
                              static_cast<std::uint64_t>(stamp.tv_nsec);
      }
    }
    return Status::kOk;
  }
}

Status SocketCanBus::DoSetFilters(const CanFilter* filters, int count) {
  if (fd_ < 0) {
    return Status::kFailedPrecondition;
  }
  can_filter raw[kMaxFilters];
  for (int i = 0; i < count; ++i) {
    raw[i].can_id = filters[i].id | (filters[i].extended ? CAN_EFF_FLAG : 0U);
    raw[i].can_mask = filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  if (count == 0) {  // accept everything
    raw[0].can_id = 0;
    raw[0].can_mask = 0;
    count = 1;
  }
  return ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw, sizeof(can_filter) * static_cast<unsigned>(count)) == 0
             ? Status::kOk
             : Status::kInvalidArgument;
}

}  // namespace exo::hal
