// SPDX-License-Identifier: MIT
// BxCanModel's modes, time, error counters and bus-off recovery (bxcan_model.hpp).
#pragma once

namespace exo::hal::testing {

// Fig. 336: Normal -> Init on INRQ.!SLEEP, Normal -> Sleep on SLEEP.!INRQ, both after the frame
// on the wire; Init <-> Sleep at once; to Normal on !INRQ.!SLEEP after 11 recessive bits.
inline void BxCanModel::EvaluateMode() {
  const bool inrq = (mcr_ & bxcan::kMcrInrq) != 0;
  const bool sleep = (mcr_ & bxcan::kMcrSleep) != 0;
  const bool to_normal = !inrq && !sleep;
  if (!to_normal) syncing_ = false;
  if (inrq && !sleep && mode_ != Mode::kInit && !(mode_ == Mode::kNormal && busy_)) {
    EnterMode(Mode::kInit);
  } else if (sleep && !inrq && mode_ != Mode::kSleep && !(mode_ == Mode::kNormal && busy_)) {
    EnterMode(Mode::kSleep);
  } else if (to_normal && mode_ != Mode::kNormal && !syncing_) {
    syncing_ = true;
    sync_since_ns_ = now_ns_;
  }
}

inline void BxCanModel::EnterMode(Mode mode) {
  mode_ = mode;
  syncing_ = false;
  if (mode == Mode::kSleep && (ier_ & bxcan::kIerSlkie) != 0) slaki_ = true;
  if (mode != Mode::kSleep) slaki_ = false;  // SLAK clear clears SLAKI
  if (mode == Mode::kInit && bus_off_) recovery_armed_ = true;
}

inline bool BxCanModel::Recovering() const {
  return bus_off_ && mode_ == Mode::kNormal && ((mcr_ & bxcan::kMcrAbom) != 0 || recovery_armed_);
}

inline void BxCanModel::CountRecovery(std::uint64_t bits) {
  if (!Recovering()) return;
  recovery_bits_ += bits;
  if (recovery_bits_ < 128 * 11) return;
  const std::uint32_t before = ErrorFlags();
  bus_off_ = false;
  tec_ = rec_ = 0;
  recovery_armed_ = false;
  recovery_bits_ = 0;
  UpdateErrorFlags(before);
}

inline void BxCanModel::Elapse(std::uint64_t now_ns, bool recessive_idle) {
  std::uint64_t counted_from = now_ns_;
  now_ns_ = now_ns > now_ns_ ? now_ns : now_ns_;
  if (!recessive_idle) {
    sync_since_ns_ = now_ns_;  // busy or dominant: the 11 recessive bits start over
    return;
  }
  if (syncing_ && now_ns_ - sync_since_ns_ >= SyncNs()) {
    EnterMode(Mode::kNormal);
    const std::uint64_t synced = sync_since_ns_ + SyncNs();
    counted_from = synced > counted_from ? synced : counted_from;
  }
  CountRecovery((now_ns_ - counted_from) / BitTimeNs());
}

// A frame's end (ACK delimiter, EOF, intermission) is a run of 11 recessive bits, unless the
// wire is held dominant.
inline void BxCanModel::FrameEnded(bool recessive_tail) {
  busy_ = false;
  if (recessive_tail) {
    sync_since_ns_ = now_ns_ >= SyncNs() ? now_ns_ - SyncNs() : 0;
    if (syncing_) EnterMode(Mode::kNormal);
    CountRecovery(11);
  }
  EvaluateMode();
}

inline std::uint64_t BxCanModel::NextEventNs() const {
  std::uint64_t next = ~0ULL;
  if (syncing_) next = sync_since_ns_ + SyncNs();
  if (Recovering()) {
    const std::uint64_t done = now_ns_ + (128 * 11 - recovery_bits_) * BitTimeNs();
    next = done < next ? done : next;
  }
  return next;
}

inline void BxCanModel::AddTec(std::uint32_t amount) {
  const std::uint32_t before = ErrorFlags();
  tec_ += amount;
  if (tec_ > 255 && !bus_off_) {
    bus_off_ = true;  // the mailboxes stay pending (section 32.7.6)
    recovery_armed_ = false;
    recovery_bits_ = 0;
  }
  UpdateErrorFlags(before);
}

inline void BxCanModel::SetLec(std::uint32_t lec) {
  lec_ = lec;
  if (lec != 0 && (ier_ & bxcan::kIerLecie) != 0) erri_ = true;
}

// ERRI: an ESR flag rose while its enable was set.
inline void BxCanModel::UpdateErrorFlags(std::uint32_t before) {
  const std::uint32_t rose = ErrorFlags() & ~before;
  if (((rose & bxcan::kEsrEwgf) != 0 && (ier_ & bxcan::kIerEwgie) != 0) ||
      ((rose & bxcan::kEsrEpvf) != 0 && (ier_ & bxcan::kIerEpvie) != 0) ||
      ((rose & bxcan::kEsrBoff) != 0 && (ier_ & bxcan::kIerBofie) != 0)) {
    erri_ = true;
  }
}

}  // namespace exo::hal::testing
