// SPDX-License-Identifier: MIT
#include "exo/hal/slcan_socket_bus.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace exo::hal {
namespace {

std::uint64_t MonotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1000000000ULL +
         static_cast<std::uint64_t>(now.tv_nsec);
}

}  // namespace

SlcanSocketBus::~SlcanSocketBus() {
  Close();
}

Status SlcanSocketBus::Listen(const char* path) {
  if (listen_fd_ >= 0) return Status::kFailedPrecondition;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::size_t length = std::strlen(path);
  if (length == 0 || length >= sizeof address.sun_path) return Status::kInvalidArgument;
  std::memcpy(address.sun_path, path, length + 1);
  std::memcpy(path_.data(), path, length + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Status::kUnavailable;
  (void)::unlink(path);  // a socket file left by an earlier run
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(fd, 1) != 0) {
    ::close(fd);
    return Status::kUnavailable;
  }
  listen_fd_ = fd;
  return Status::kOk;
}

Status SlcanSocketBus::Accept(int timeout_ms) {
  if (listen_fd_ < 0 || fd_ >= 0) return Status::kFailedPrecondition;
  pollfd waiting{listen_fd_, POLLIN, 0};
  if (::poll(&waiting, 1, timeout_ms) <= 0) return Status::kTimeout;
  const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (fd < 0) return Status::kUnavailable;
  fd_ = fd;
  peer_closed_ = false;
  return Status::kOk;
}

void SlcanSocketBus::Close() {
  if (fd_ >= 0) ::close(fd_);
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    (void)::unlink(path_.data());
  }
  fd_ = listen_fd_ = -1;
}

void SlcanSocketBus::ReadAvailable() {
  if (fd_ < 0) return;
  char bytes[512];
  // Bounded: at most what fits in the queue's worth of shortest lines ('t', 3 digits, 0, \r).
  for (int reads = 0; reads < 16 && queue_count_ < kQueue; ++reads) {
    const ssize_t got = ::read(fd_, bytes, sizeof bytes);
    if (got == 0) {
      peer_closed_ = true;
      return;
    }
    if (got < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) peer_closed_ = true;
      return;
    }
    const std::uint64_t now_ns = MonotonicNs();
    for (ssize_t i = 0; i < got; ++i) {
      CanFrame frame;
      const Status status = decoder_.Feed(bytes[i], &frame);
      if (status == Status::kMalformed) {
        ++mutable_counters().rx_malformed;
        continue;
      }
      if (status != Status::kOk) continue;
      if (!FilterAccepts(filters_.data(), filter_count_, frame)) {
        ++mutable_counters().rx_filtered;
        continue;
      }
      if (queue_count_ == kQueue) {
        ++mutable_counters().rx_overruns;
        continue;
      }
      frame.timestamp_ns = now_ns;
      queue_[static_cast<std::size_t>((queue_head_ + queue_count_) % kQueue)] = frame;
      ++queue_count_;
    }
    if (got < static_cast<ssize_t>(sizeof bytes)) return;
  }
}

int SlcanSocketBus::Dequeue(CanFrame* out, int capacity) {
  ReadAvailable();
  int n = 0;
  for (; n < capacity && queue_count_ > 0; ++n) {
    out[n] = queue_[static_cast<std::size_t>(queue_head_)];
    queue_head_ = (queue_head_ + 1) % kQueue;
    --queue_count_;
  }
  return n;
}

int SlcanSocketBus::TakeQueued(CanFrame* out, int capacity) {
  const int n = Dequeue(out, capacity);
  mutable_counters().rx_frames += static_cast<std::uint32_t>(n);
  return n;
}

Status SlcanSocketBus::DoSend(const CanFrame& frame) {
  if (fd_ < 0 || peer_closed_) return Status::kUnavailable;
  char line[kSlcanMaxLine];
  const int length = EncodeSlcan(frame, line, kSlcanMaxLine);
  if (length == 0) return Status::kInvalidArgument;
  int sent = 0;
  // The socket is non-blocking for reads; a full send buffer is waited out (the peer is slow,
  // not gone), at most 1 s.
  for (int attempts = 0; sent < length && attempts < 1000; ++attempts) {
    const ssize_t n =
        ::send(fd_, line + sent, static_cast<std::size_t>(length - sent), MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<int>(n);
      continue;
    }
    if (n < 0 && errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) {
      peer_closed_ = true;
      return Status::kUnavailable;
    }
    pollfd writable{fd_, POLLOUT, 0};
    (void)::poll(&writable, 1, 1);
  }
  return sent == length ? Status::kOk : Status::kTimeout;
}

Status SlcanSocketBus::DoReceive(CanFrame* frame, std::uint64_t deadline_us) {
  for (;;) {
    if (Dequeue(frame, 1) == 1) return Status::kOk;  // Receive counts it
    if (fd_ < 0 || peer_closed_) return Status::kUnavailable;
    const std::uint64_t now_us = MonotonicNs() / 1000U;
    if (now_us >= deadline_us) return Status::kTimeout;
    const std::uint64_t wait_ms = (deadline_us - now_us + 999U) / 1000U;
    pollfd readable{fd_, POLLIN, 0};
    (void)::poll(&readable, 1, wait_ms > 1000U ? 1000 : static_cast<int>(wait_ms));
  }
}

Status SlcanSocketBus::DoSetFilters(const CanFilter* filters, int count) {
  for (int i = 0; i < count; ++i) filters_[static_cast<std::size_t>(i)] = filters[i];
  filter_count_ = count;
  return Status::kOk;
}

}  // namespace exo::hal
