// SPDX-License-Identifier: MIT
// A register model of one bxCAN cell (RM0090 rev 21, chapter 32), for running the bxCAN driver on
// the host. Registers at their offsets with their reset values and access types: the rc_w1 flags
// (MSR, TSR, RFxR) clear only where a 1 is written, so a driver's REG |= BIT clears the other set
// flags as on the silicon; BTR only in init mode, a mailbox only while empty, the filter block
// (CAN1's cell) as bxcan_filters.hpp says. Undefined-at-reset registers hold a pattern.
//
// Behaviour: the mode handshakes (INRQ/INAK, SLEEP/SLAK: entering init or sleep waits for the
// frame on the wire to end, leaving them waits for 11 recessive bits), the three mailboxes (TME,
// TXRQ, RQCP/TXOK/ALST/TERR, CODE, LOW; order by identifier or, TXFP = 1, by request; abort),
// both receive FIFOs (FMP, FULL, FOVR, RFLM, RFOM), the error counters (ACK errors stop raising
// TEC at error passive, as ISO 11898-1 says; bit errors on a bus held dominant take it to
// bus-off), bus-off (mailboxes stay pending) and its recovery (ABOM, or an init-mode round trip,
// then 128 x 11 recessive bits in normal mode), and the four interrupt lines as levels.
// Not modelled: time-triggered mode, the loop-back and silent test modes, the debug freeze.
//
// The wire (bxcan_wire.hpp) moves the frames and the time; the model is told of both.
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/bxcan_registers.hpp"
#include "exo/hal/testing/bxcan_filters.hpp"

namespace exo::hal::testing {

// A frame on the wire, in the mailbox registers' layout (bit 0 of ir is 0).
struct BxCanWireFrame {
  std::uint32_t ir = 0, dlc = 0, lo = 0, hi = 0;
  // Arbitration (ISO 11898-1): base ID, then RTR or SRR, IDE, the 18 extension bits, RTR. Lower
  // wins (a dominant bit is 0).
  std::uint32_t ArbitrationKey() const {
    const bool ide = (ir & bxcan::kIrIde) != 0;
    const bool rtr = (ir & bxcan::kIrRtr) != 0;
    const std::uint32_t base = ir >> 21;
    if (!ide) return base << 21 | (rtr ? 1U : 0U) << 20;
    return base << 21 | 1U << 20 | 1U << 19 | ((ir >> 3) & 0x3FFFFU) << 1 | (rtr ? 1U : 0U);
  }
  // Bits on the wire with the interframe space, stuff bits left out.
  std::uint32_t Bits() const {
    const std::uint32_t data = (ir & bxcan::kIrRtr) != 0 ? 0 : 8 * (dlc > 8 ? 8 : dlc);
    return ((ir & bxcan::kIrIde) != 0 ? 67U : 47U) + data;
  }
};

enum class BxCanAttempt { kOk, kAckError, kBitError, kArbitrationLost };

class BxCanModel {
 public:
  static constexpr std::uint32_t kUndefined = 0xA5A5A5A4;  // bit 0 (TXRQ) reads 0

  // `filter_master`: CAN1's model for a CAN2 cell (nullptr: this cell owns the filter block).
  explicit BxCanModel(BxCanModel* filter_master = nullptr, std::uint32_t pclk_hz = 42000000)
      : master_(filter_master != nullptr ? filter_master : this),
        is_can2_(filter_master != nullptr),
        pclk_hz_(pclk_hz) {
    Reset();
  }
  void SetOnChange(void (*hook)(void*), void* context) {
    on_change_ = hook;
    change_context_ = context;
  }

  std::uint32_t Read(std::uint32_t offset) const;
  void Write(std::uint32_t offset, std::uint32_t value);

  // The interrupt lines (section 32.8), as levels.
  bool TxLine() const {
    return (ier_ & bxcan::kIerTmeie) != 0 && (box_[0].rqcp || box_[1].rqcp || box_[2].rqcp);
  }
  bool RxLine(int f) const {
    return ((ier_ & bxcan::IerFmpie(f)) != 0 && fifo_[f].count != 0) ||
           ((ier_ & bxcan::IerFfie(f)) != 0 && fifo_[f].full) ||
           ((ier_ & bxcan::IerFovie(f)) != 0 && fifo_[f].fovr);
  }
  bool SceLine() const {
    return ((ier_ & bxcan::kIerErrie) != 0 && erri_) || ((ier_ & bxcan::kIerWkuie) != 0 && wkui_) ||
           ((ier_ & bxcan::kIerSlkie) != 0 && slaki_);
  }
  bool AnyLine() const { return TxLine() || RxLine(0) || RxLine(1) || SceLine(); }

  // The wire's side.
  bool Online() const { return mode_ == Mode::kNormal && !bus_off_; }
  bool InSleep() const { return mode_ == Mode::kSleep; }
  std::uint64_t BitTimeNs() const {
    const std::uint64_t quanta = 3 + ((btr_ >> 16) & 0xFU) + ((btr_ >> 20) & 7U);
    return quanta * ((btr_ & 0x3FFU) + 1) * 1000000000ULL / pclk_hz_;
  }
  int NextMailbox() const;  // the mailbox this cell offers to the arbitration, or -1
  BxCanWireFrame MailboxFrame(int n) const {
    return {box_[n].ir & ~bxcan::kIrTxrq, box_[n].dt & 0xFU, box_[n].lo, box_[n].hi};
  }
  void StartTransmit(int n) { transmitting_ = n; }
  void EndTransmit(BxCanAttempt result);
  void Receive(const BxCanWireFrame& frame);  // a frame the wire carried without error
  void SawStartOfFrame();                     // any frame begins (sleep: wake-up)
  // Time [ns] passed with the bus idle and recessive (true), busy, or held dominant.
  void Elapse(std::uint64_t now_ns, bool recessive_idle);
  std::uint64_t NextEventNs() const;  // the next handshake or recovery to complete, or ~0
  void FrameEnded(bool recessive_tail);
  void FrameBegan() { busy_ = true; }
  void Notify() const {
    if (on_change_ != nullptr) on_change_(change_context_);
  }

  // Test hooks: what 32 failed transmissions would do; a bus-off recovery's progress.
  void InjectBusOff() { AddTec(300); }
  std::uint32_t tec() const { return tec_; }
  std::uint32_t rec() const { return rec_; }
  bool bus_off() const { return bus_off_; }

 private:
  enum class Mode { kSleep, kInit, kNormal };
  struct Mailbox {
    std::uint32_t ir, dt, lo, hi;
    bool pending, rqcp, txok, alst, terr, abrq;
    std::uint32_t sequence;
  };
  struct Message {
    std::uint32_t ir, dt, lo, hi;
  };
  struct Fifo {
    std::array<Message, bxcan::kFifoDepth> message;
    int count;
    bool full, fovr;
  };

  void Reset();
  void EvaluateMode();
  void EnterMode(Mode mode);
  void Complete(int n, bool ok);
  void AddTec(std::uint32_t amount);
  void SetLec(std::uint32_t lec);
  void UpdateErrorFlags(std::uint32_t before);
  bool Recovering() const;
  void CountRecovery(std::uint64_t bits);
  std::uint32_t ErrorFlags() const {
    return (tec_ >= 96 || rec_ >= 96 ? bxcan::kEsrEwgf : 0U) |
           (tec_ > 127 || rec_ > 127 ? bxcan::kEsrEpvf : 0U) | (bus_off_ ? bxcan::kEsrBoff : 0U);
  }
  std::uint32_t ReadTsr() const;
  void WriteTsr(std::uint32_t value);
  void WriteRfr(int f, std::uint32_t value);
  bool Precedes(int a, int b) const;  // mailbox a leaves before mailbox b
  std::uint64_t SyncNs() const { return 11 * BitTimeNs(); }

  BxCanModel* master_;
  bool is_can2_;
  std::uint32_t pclk_hz_;
  void (*on_change_)(void*) = nullptr;
  void* change_context_ = nullptr;
  BxCanFilterBlock filters_;  // used in CAN1's cell only

  std::uint32_t mcr_ = 0, ier_ = 0, btr_ = 0, lec_ = 0;
  Mode mode_ = Mode::kSleep;
  bool erri_ = false, wkui_ = false, slaki_ = false;
  bool busy_ = false;     // a frame on the wire: init and sleep wait for its end
  bool syncing_ = false;  // waiting for 11 recessive bits to leave init or sleep
  std::uint64_t sync_since_ns_ = 0;
  std::uint64_t now_ns_ = 0;
  std::array<Mailbox, bxcan::kMailboxes> box_{};
  std::uint32_t next_sequence_ = 0;
  int transmitting_ = -1;
  std::array<Fifo, 2> fifo_{};
  std::uint32_t tec_ = 0, rec_ = 0;
  bool bus_off_ = false;
  bool recovery_armed_ = false;      // ABOM = 0: an init-mode round trip since the bus-off
  std::uint64_t recovery_bits_ = 0;  // recessive bits counted towards 128 x 11
};

}  // namespace exo::hal::testing

#include "exo/hal/testing/bxcan_model_impl.hpp"
#include "exo/hal/testing/bxcan_model_modes.hpp"
