// SPDX-License-Identifier: MIT
// BxCanModel's registers and behaviour (bxcan_model.hpp); section numbers are RM0090's.
#pragma once

namespace exo::hal::testing {

inline void BxCanModel::Reset() {
  mcr_ = 0x00010002;  // DBF, SLEEP
  ier_ = 0;
  btr_ = 0x01230000;
  lec_ = 0;
  mode_ = Mode::kSleep;
  erri_ = wkui_ = slaki_ = false;
  syncing_ = false;
  for (Mailbox& box : box_) {
    box = Mailbox{kUndefined, kUndefined, kUndefined, kUndefined, false, false,
                  false,      false,      false,      false,      0};
  }
  transmitting_ = -1;
  for (Fifo& fifo : fifo_) {
    fifo.count = 0;
    fifo.full = fifo.fovr = false;
    for (Message& m : fifo.message) m = Message{kUndefined, kUndefined, kUndefined, kUndefined};
  }
  tec_ = rec_ = 0;
  bus_off_ = false;
  recovery_armed_ = false;
  recovery_bits_ = 0;
  if (!is_can2_) filters_.Reset();
}

inline std::uint32_t BxCanModel::Read(std::uint32_t offset) const {
  if (offset >= bxcan::kFmr) return is_can2_ ? 0U : filters_.Read(offset);  // CAN2: unverified
  switch (offset) {
    case bxcan::kMcr:
      return mcr_;
    case bxcan::kMsr:
      return (mode_ == Mode::kInit ? bxcan::kMsrInak : 0U) |
             (mode_ == Mode::kSleep ? bxcan::kMsrSlak : 0U) | (erri_ ? bxcan::kMsrErri : 0U) |
             (wkui_ ? bxcan::kMsrWkui : 0U) | (slaki_ ? bxcan::kMsrSlaki : 0U) |
             (transmitting_ >= 0 ? bxcan::kMsrTxm : 0U) | bxcan::kMsrSamp | bxcan::kMsrRx;
    case bxcan::kTsr:
      return ReadTsr();
    case bxcan::kRf0r:
    case bxcan::kRf0r + 4: {
      const Fifo& f = fifo_[(offset - bxcan::kRf0r) / 4];
      return static_cast<std::uint32_t>(f.count) | (f.full ? bxcan::kRfrFull : 0U) |
             (f.fovr ? bxcan::kRfrFovr : 0U);
    }
    case bxcan::kIer:
      return ier_;
    case bxcan::kEsr:
      return ErrorFlags() | lec_ << bxcan::kEsrLecShift | (tec_ & 0xFFU) << bxcan::kEsrTecShift |
             (rec_ & 0xFFU) << bxcan::kEsrRecShift;
    case bxcan::kBtr:
      return btr_;
    default:
      break;
  }
  if (offset >= bxcan::kTxMailbox && offset < bxcan::kRxFifo) {
    const Mailbox& b = box_[(offset - bxcan::kTxMailbox) / 16];
    const std::uint32_t words[4] = {b.ir, b.dt, b.lo, b.hi};
    return words[(offset % 16) / 4];
  }
  if (offset >= bxcan::kRxFifo && offset < bxcan::RxFifo(2)) {
    const Message& m = fifo_[(offset - bxcan::kRxFifo) / 16].message[0];  // the output mailbox
    const std::uint32_t words[4] = {m.ir, m.dt, m.lo, m.hi};
    return words[(offset % 16) / 4];
  }
  return 0;  // reserved
}

inline void BxCanModel::Write(std::uint32_t offset, std::uint32_t value) {
  if (offset >= bxcan::kFmr) {
    if (!is_can2_) filters_.Write(offset, value);
  } else if (offset == bxcan::kMcr) {
    if ((value & bxcan::kMcrReset) != 0) {
      Reset();  // master reset: back to sleep, FIFOs and MCR at reset (section 32.9.2)
    } else {
      mcr_ = value & 0x000100FFU;
      EvaluateMode();
    }
  } else if (offset == bxcan::kMsr) {
    erri_ = erri_ && (value & bxcan::kMsrErri) == 0;
    wkui_ = wkui_ && (value & bxcan::kMsrWkui) == 0;
    slaki_ = slaki_ && (value & bxcan::kMsrSlaki) == 0;
  } else if (offset == bxcan::kTsr) {
    WriteTsr(value);
  } else if (offset == bxcan::kRf0r || offset == bxcan::kRf0r + 4) {
    WriteRfr(static_cast<int>((offset - bxcan::kRf0r) / 4), value);
  } else if (offset == bxcan::kIer) {
    ier_ = value & 0x00038F7FU;
  } else if (offset == bxcan::kEsr) {
    lec_ = (value >> bxcan::kEsrLecShift) & 7U;
  } else if (offset == bxcan::kBtr) {
    if (mode_ == Mode::kInit) btr_ = value & 0xC37F03FFU;
  } else if (offset >= bxcan::kTxMailbox && offset < bxcan::kRxFifo) {
    const int n = static_cast<int>((offset - bxcan::kTxMailbox) / 16);
    Mailbox& b = box_[n];
    if (!b.pending) {  // write-protected while a request is pending
      const std::uint32_t word = (offset % 16) / 4;
      if (word == 0) {
        b.ir = value;
        if ((value & bxcan::kIrTxrq) != 0) {
          b.pending = true;
          b.rqcp = b.txok = b.alst = b.terr = false;
          b.sequence = next_sequence_++;
        }
      } else if (word == 1) {
        b.dt = value & 0xFFFF010FU;
      } else if (word == 2) {
        b.lo = value;
      } else {
        b.hi = value;
      }
    }
  }
  Notify();
}

inline std::uint32_t BxCanModel::ReadTsr() const {
  std::uint32_t tsr = 0;
  int pending = 0;
  int lowest = -1;  // the pending mailbox that leaves last
  int free_box = -1;
  for (int n = 0; n < bxcan::kMailboxes; ++n) {
    const Mailbox& b = box_[n];
    tsr |= (b.rqcp ? bxcan::TsrRqcp(n) : 0U) | (b.txok ? bxcan::TsrTxok(n) : 0U) |
           (b.alst ? bxcan::TsrAlst(n) : 0U) | (b.terr ? bxcan::TsrTerr(n) : 0U) |
           (b.abrq ? bxcan::TsrAbrq(n) : 0U);
    if (!b.pending) {
      tsr |= bxcan::TsrTme(n);
      if (free_box < 0) free_box = n;  // the lowest free one (unverified)
      continue;
    }
    ++pending;
    if (lowest < 0 || Precedes(lowest, n)) lowest = n;
  }
  if (pending > 1) tsr |= bxcan::TsrLow(lowest);
  const int code = free_box >= 0 ? free_box : lowest;
  return tsr | static_cast<std::uint32_t>(code) << bxcan::kTsrCodeShift;
}

inline void BxCanModel::WriteTsr(std::uint32_t value) {
  for (int n = 0; n < bxcan::kMailboxes; ++n) {
    Mailbox& b = box_[n];
    if ((value & bxcan::TsrRqcp(n)) != 0) b.rqcp = b.txok = b.alst = b.terr = false;
    if ((value & bxcan::TsrAbrq(n)) != 0 && b.pending) {
      if (transmitting_ == n) {
        b.abrq = true;  // on the wire: it ends with the frame, sent or not
      } else {
        b.pending = false;
        b.rqcp = true;
        b.txok = false;
      }
    }
  }
}

inline void BxCanModel::WriteRfr(int f, std::uint32_t value) {
  Fifo& fifo = fifo_[f];
  if ((value & bxcan::kRfrFull) != 0) fifo.full = false;
  if ((value & bxcan::kRfrFovr) != 0) fifo.fovr = false;
  if ((value & bxcan::kRfrRfom) != 0 && fifo.count > 0) {
    for (int k = 0; k + 1 < bxcan::kFifoDepth; ++k) fifo.message[k] = fifo.message[k + 1];
    --fifo.count;
  }
}

inline bool BxCanModel::Precedes(int a, int b) const {
  if ((mcr_ & bxcan::kMcrTxfp) != 0) return box_[a].sequence < box_[b].sequence;
  const std::uint32_t ka = MailboxFrame(a).ArbitrationKey();
  const std::uint32_t kb = MailboxFrame(b).ArbitrationKey();
  return ka < kb || (ka == kb && a < b);
}

inline int BxCanModel::NextMailbox() const {
  if (!Online() || transmitting_ >= 0) return transmitting_;
  int pick = -1;
  for (int n = 0; n < bxcan::kMailboxes; ++n) {
    if (box_[n].pending && (pick < 0 || Precedes(n, pick))) pick = n;
  }
  return pick;
}

inline void BxCanModel::Complete(int n, bool ok) {
  Mailbox& b = box_[n];
  b.pending = false;
  b.abrq = false;
  b.rqcp = true;
  b.txok = ok;
}

inline void BxCanModel::EndTransmit(BxCanAttempt result) {
  const int n = transmitting_;
  transmitting_ = -1;
  if (n < 0) return;
  Mailbox& b = box_[n];
  const std::uint32_t before = ErrorFlags();
  if (result == BxCanAttempt::kOk) {
    if (tec_ > 0) --tec_;
    SetLec(0);
    Complete(n, true);
  } else {
    b.alst = result == BxCanAttempt::kArbitrationLost;
    b.terr = result != BxCanAttempt::kArbitrationLost;
    if (result == BxCanAttempt::kAckError) {
      SetLec(3);
      if (tec_ < 128) AddTec(8);  // an error-passive node's ACK errors do not count
    } else if (result == BxCanAttempt::kBitError) {
      SetLec(5);
      AddTec(8);
    }
    if (b.abrq || (mcr_ & bxcan::kMcrNart) != 0) Complete(n, false);
  }
  UpdateErrorFlags(before);
}

inline void BxCanModel::Receive(const BxCanWireFrame& frame) {
  if (!Online() || master_->filters_.finit()) return;
  const int can2sb = master_->filters_.can2_start();
  int f = 0;
  int fmi = 0;
  const bool taken = is_can2_
                         ? master_->filters_.Match(frame.ir, can2sb, bxcan::kFilterBanks, &f, &fmi)
                         : master_->filters_.Match(frame.ir, 0, can2sb, &f, &fmi);
  const std::uint32_t before = ErrorFlags();
  if (rec_ > 127) {
    rec_ = 120;
  } else if (rec_ > 0) {
    --rec_;
  }
  UpdateErrorFlags(before);
  if (!taken) return;
  Fifo& fifo = fifo_[f];
  const Message m{frame.ir, frame.dlc | static_cast<std::uint32_t>(fmi) << 8, frame.lo, frame.hi};
  if (fifo.count == bxcan::kFifoDepth) {
    fifo.fovr = true;
    if ((mcr_ & bxcan::kMcrRflm) == 0) fifo.message[bxcan::kFifoDepth - 1] = m;  // overwritten
    return;
  }
  fifo.message[fifo.count++] = m;
  if (fifo.count == bxcan::kFifoDepth) fifo.full = true;
}

inline void BxCanModel::SawStartOfFrame() {
  if (mode_ != Mode::kSleep) return;
  wkui_ = true;
  if ((mcr_ & bxcan::kMcrAwum) != 0) {
    mcr_ &= ~bxcan::kMcrSleep;
    EvaluateMode();
  }
}

}  // namespace exo::hal::testing
