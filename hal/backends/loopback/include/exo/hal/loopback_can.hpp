// SPDX-License-Identifier: MIT
// In-memory CAN: nodes attached to one medium see every frame the others send (never their own),
// through their acceptance filters, into a fixed ring per node. A node may instead have a
// synchronous handler (a simulated device): it is called on delivery and may send in response,
// all in the caller's thread, so an in-process closed loop is deterministic and needs no threads.
// Receive on an empty ring returns kTimeout at once: in one thread nothing else can arrive.
// The medium can be taken down (every Send fails with kBusOff) to inject a bus fault.
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/can.hpp"

namespace exo::hal {

class LoopbackNode;

// What a simulated device implements to receive frames synchronously.
class FrameHandler {
 public:
  virtual void OnFrame(const CanFrame& frame) = 0;

 protected:
  ~FrameHandler() = default;
};

class LoopbackMedium {
 public:
  static constexpr int kMaxNodes = 4;

  Status Attach(LoopbackNode* node) {
    if (count_ >= kMaxNodes) {
      return Status::kCapacityExceeded;
    }
    nodes_[count_++] = node;
    return Status::kOk;
  }
  void SetDown(bool down) { down_ = down; }
  bool down() const { return down_; }
  inline void Broadcast(const LoopbackNode* sender, const CanFrame& frame);

 private:
  std::array<LoopbackNode*, kMaxNodes> nodes_{};
  int count_ = 0;
  bool down_ = false;
};

class LoopbackNode final : public CanBus {
 public:
  static constexpr int kQueueCapacity = 64;

  explicit LoopbackNode(LoopbackMedium* medium, FrameHandler* handler = nullptr)
      : medium_(medium), handler_(handler) {}

  // Called by the medium for every frame another node sent.
  void Deliver(const CanFrame& frame) {
    if (!FilterAccepts(filters_.data(), filter_count_, frame)) {
      ++mutable_counters().rx_filtered;
      return;
    }
    if (handler_ != nullptr) {
      handler_->OnFrame(frame);
      return;
    }
    if (size_ == kQueueCapacity) {
      ++mutable_counters().rx_overruns;
      return;
    }
    queue_[(head_ + size_) % kQueueCapacity] = frame;
    ++size_;
  }

  int pending() const { return size_; }
  void Clear() { size_ = 0; }

 private:
  Status DoSend(const CanFrame& frame) override {
    if (medium_->down()) {
      return Status::kBusOff;
    }
    medium_->Broadcast(this, frame);
    return Status::kOk;
  }
  Status DoReceive(CanFrame* frame, std::uint64_t /*deadline_us*/) override {
    if (size_ == 0) {
      return medium_->down() ? Status::kBusOff : Status::kTimeout;
    }
    *frame = queue_[head_];
    head_ = (head_ + 1) % kQueueCapacity;
    --size_;
    return Status::kOk;
  }
  Status DoSetFilters(const CanFilter* filters, int count) override {
    for (int i = 0; i < count; ++i) {
      filters_[i] = filters[i];
    }
    filter_count_ = count;
    return Status::kOk;
  }

  LoopbackMedium* medium_;
  FrameHandler* handler_;
  std::array<CanFrame, kQueueCapacity> queue_{};
  int head_ = 0;
  int size_ = 0;
  std::array<CanFilter, kMaxFilters> filters_{};
  int filter_count_ = 0;
};

inline void LoopbackMedium::Broadcast(const LoopbackNode* sender, const CanFrame& frame) {
  for (int i = 0; i < count_; ++i) {
    if (nodes_[i] != sender) {
      nodes_[i]->Deliver(frame);
    }
  }
}

}  // namespace exo::hal
