// SPDX-License-Identifier: MIT
#include "exo/hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <ctime>

#include "exo/hal/host_clock.hpp"

namespace exo::hal {

std::uint64_t KernelStampOnMonotonicNs(std::uint64_t realtime_ns,
                                       std::int64_t monotonic_minus_realtime_ns) {
  if (realtime_ns == 0) {
    return 0;
  }
  const auto shift = static_cast<std::uint64_t>(
      monotonic_minus_realtime_ns < 0 ? -monotonic_minus_realtime_ns : monotonic_minus_realtime_ns);
  if (monotonic_minus_realtime_ns >= 0) {
    return realtime_ns + shift;
  }
  return realtime_ns > shift ? realtime_ns - shift : 1;
}

std::int64_t MonotonicMinusRealtimeNs() {
  const auto ns = [](clockid_t clock) {
    timespec t{};
    clock_gettime(clock, &t);
    return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL +
           static_cast<std::int64_t>(t.tv_nsec);
  };
  // The realtime read bracketed by two monotonic ones, the tightest of three tries: a preemption
  // between the reads (seconds of it in a loaded virtual machine) would move every stamp of the
  // batch by its length.
  std::int64_t best_gap = INT64_MAX;
  std::int64_t sampled = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::int64_t before = ns(CLOCK_MONOTONIC);
    const std::int64_t real = ns(CLOCK_REALTIME);
    const std::int64_t after = ns(CLOCK_MONOTONIC);
    if (after - before < best_gap) {
      best_gap = after - before;
      sampled = before + (after - before) / 2 - real;
    }
  }
  // One value for the process, moved only by a wall-clock step (over 50 us): the stamps of frames
  // read in different batches and on different sockets keep the kernel's order (exo-plant merges
  // its two buses by stamp).
  static std::atomic<std::int64_t> held{INT64_MIN};
  const std::int64_t current = held.load(std::memory_order_relaxed);
  constexpr std::int64_t kStepNs = 50000;
  if (current == INT64_MIN || sampled - current > kStepNs || current - sampled > kStepNs) {
    held.store(sampled, std::memory_order_relaxed);
    return sampled;
  }
  return current;
}

SocketCanBus::~SocketCanBus() {
  Close();
}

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
  for (int attempt = 0;; ++attempt) {
    if (ahead_next_ < ahead_count_) {
      *frame = ahead_[ahead_next_++];
      return Status::kOk;
    }
    // Past the deadline the poll still looks once without waiting: a queued frame is not late.
    const std::uint64_t now = deadline_us == 0 ? 0 : MonotonicMicros();  // 0: look, never wait
    const std::uint64_t wait_us = deadline_us > now ? deadline_us - now : 0;
    if (attempt > 0 && wait_us == 0) {
      return Status::kTimeout;  // only error frames or interrupted reads until the deadline
    }
    timespec timeout{static_cast<time_t>(wait_us / 1000000ULL),
                     static_cast<long>((wait_us % 1000000ULL) * 1000ULL)};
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
    // Reading also consumes the error the kernel reports once when the interface went down.
    const Status status = ReadAhead();
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
      return Status::kBusOff;  // the interface went down
    }
    if (status != Status::kOk) {
      return status;
    }
  }
}

int SocketCanBus::TakeQueued(CanFrame* out, int capacity) {
  int taken = 0;
  // Each pass either fills `out` or finds the kernel's queue shorter than the read-ahead buffer.
  for (int pass = 0; fd_ >= 0 && taken < capacity && pass <= capacity / kReadAhead; ++pass) {
    if (ahead_next_ == ahead_count_) {
      if (ReadAhead() != Status::kOk) {
        mutable_counters().bus_off = true;
      }
    }
    const bool queue_was_short = ahead_count_ < kReadAhead;
    while (taken < capacity && ahead_next_ < ahead_count_) {
      out[taken++] = ahead_[ahead_next_++];
      ++mutable_counters().rx_frames;
    }
    if (queue_was_short && ahead_next_ == ahead_count_) {
      break;
    }
  }
  return taken;
}

Status SocketCanBus::ReadAhead() {
  std::array<can_frame, kReadAhead> raw{};
  std::array<std::array<char, CMSG_SPACE(sizeof(timespec))>, kReadAhead> control{};
  std::array<iovec, kReadAhead> io{};
  std::array<mmsghdr, kReadAhead> messages{};
  for (int i = 0; i < kReadAhead; ++i) {
    io[i] = iovec{&raw[i], sizeof(can_frame)};
    messages[i].msg_hdr.msg_iov = &io[i];
    messages[i].msg_hdr.msg_iovlen = 1;
    messages[i].msg_hdr.msg_control = control[i].data();
    messages[i].msg_hdr.msg_controllen = control[i].size();
  }
  const int got = ::recvmmsg(fd_, messages.data(), kReadAhead, MSG_DONTWAIT, nullptr);
  ahead_next_ = 0;
  ahead_count_ = 0;
  if (got < 0) {
    if (errno == EINTR || errno == EAGAIN) {
      return Status::kOk;
    }
    return errno == ENETDOWN ? Status::kBusOff : Status::kUnavailable;
  }
  Status status = Status::kOk;
  // Sampled once per read: the stamps of one batch share it (the clocks drift apart by ppm).
  const std::int64_t to_monotonic_ns = got > 0 ? MonotonicMinusRealtimeNs() : 0;
  for (int i = 0; i < got; ++i) {
    const can_frame& r = raw[i];
    if (messages[i].msg_len != sizeof(can_frame) || r.len > 8) {
      ++mutable_counters().rx_malformed;  // dropped here: the frames after it are still good
      continue;
    }
    if ((r.can_id & CAN_ERR_FLAG) != 0U) {
      ++mutable_counters().error_frames;
      if ((r.can_id & CAN_ERR_BUSOFF) != 0U) {
        status = Status::kBusOff;
      }
      continue;
    }
    CanFrame& frame = ahead_[ahead_count_++];
    frame.extended = (r.can_id & CAN_EFF_FLAG) != 0U;
    frame.remote = (r.can_id & CAN_RTR_FLAG) != 0U;
    frame.id = r.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    frame.dlc = r.len;
    std::memcpy(frame.data.data(), r.data, 8);
    frame.timestamp_ns = 0;
    msghdr& header = messages[i].msg_hdr;
    for (cmsghdr* c = CMSG_FIRSTHDR(&header); c != nullptr; c = CMSG_NXTHDR(&header, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec stamp{};
        std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
        frame.timestamp_ns =
            KernelStampOnMonotonicNs(static_cast<std::uint64_t>(stamp.tv_sec) * 1000000000ULL +
                                         static_cast<std::uint64_t>(stamp.tv_nsec),
                                     to_monotonic_ns);
      }
    }
    if (frame.timestamp_ns == 0) {
      frame.timestamp_ns = MonotonicMicros() * 1000ULL;
    }
  }
  return status;
}

Status SocketCanBus::DoSetFilters(const CanFilter* filters, int count) {
  if (fd_ < 0) {
    return Status::kFailedPrecondition;
  }
  // Frames read ahead under the old filters meet the new ones here, as the kernel's queue does.
  int kept = ahead_next_;
  for (int i = ahead_next_; i < ahead_count_; ++i) {
    if (FilterAccepts(filters, count, ahead_[i])) {
      ahead_[kept++] = ahead_[i];
    }
  }
  ahead_count_ = kept;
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
  return ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw,
                      sizeof(can_filter) * static_cast<unsigned>(count)) == 0
             ? Status::kOk
             : Status::kInvalidArgument;
}

}  // namespace exo::hal
