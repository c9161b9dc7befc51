// SPDX-License-Identifier: MIT
// The bxCAN driver behind CanController (RM0090 chapter 32), for CAN1 and CAN2 of the STM32F4.
//
// What it sets up (Start): normal mode with TXFP = 1 (the mailboxes leave in the order they were
// filled, as the backend's contract asks), RFLM = 1 (a full FIFO keeps its three oldest frames,
// as the backend's queue does), NART = 0 (retransmit until acknowledged), ABOM = 0 (the loop
// decides when to rejoin the bus, through RequestBusOffRecovery), the bit timing it is given, and
// the interrupts: TX (a mailbox finished), RX0/RX1 (a frame pending, a FIFO overrun), SCE (error
// warning, error passive, bus-off). The acceptance filters are 32-bit ID + mask banks, one per
// CanFilter, alternately on FIFO 0 and FIFO 1, so both FIFOs and both receive handlers carry
// traffic; a given ID always lands in the same FIFO, so its frames keep their order.
//
// Every register wait is bounded twice, by the board's clock and by a poll count (a clock that is
// not running yet must not hang the start), and a handshake that never completes is a returned
// kTimeout: QEMU's netduinoplus2 leaves the CAN cells unimplemented, so INAK never rises there.
//
// Flags are write-1-to-clear (MSR, TSR, RFxR): the driver writes the one bit it means, never
// REG |= BIT, which would write back and clear every other flag that was set.
//
// Bus-off: the SCE handler reports it (OnBusOffIsr); recovery needs an init-mode round trip
// (ABOM = 0) and then 128 x 11 recessive bits, and the cell raises no interrupt when BOFF clears,
// so the driver looks at BOFF whenever the backend masks interrupts (every Send, Receive and
// Flush) and reports the recovery there.
#pragma once

#include <cstdint>

#include "exo/hal/bxcan_registers.hpp"
#include "exo/hal/mcu_can.hpp"

namespace exo::hal {

// What the board supplies around the cell: its core's interrupt mask and sleep, and a clock.
class BxCanPlatform {
 public:
  virtual std::uint32_t MaskInterrupts() = 0;
  virtual void UnmaskInterrupts(std::uint32_t previous) = 0;
  virtual void WaitForInterrupt(std::uint64_t deadline_us) = 0;
  virtual std::uint64_t NowMicros() = 0;
  // Between two polls of a register handshake (a no-op on the silicon: time passes by itself).
  virtual void Relax() = 0;

 protected:
  ~BxCanPlatform() = default;
};

struct BxCanConfig {
  std::uint32_t btr = 0;     // bxcan::BitTiming::Btr(), checked by the caller's static_assert
  int first_bank = 0;        // this cell's filter banks: CAN1 from 0, CAN2 from can2_start_bank
  int can2_start_bank = 14;  // FMR.CAN2SB, written by CAN1's driver (the filter block's owner)
  bool owns_filter_block = true;  // CAN1: sets FMR.CAN2SB at Start
};

// Deliberate defects, for the tests that must fail on them; kNone is the driver.
enum class BxCanDefect { kNone, kPriorityOrder, kFifoNotReleased, kBusOffHidden };

template <typename Regs, BxCanDefect kDefect = BxCanDefect::kNone, typename Bus = McuCanBus<16>>
class BxCanController final : public CanController {
 public:
  // 10 ms, as ST's HAL and Zephyr allow; 100 000 polls for a clock that does not advance.
  static constexpr std::uint64_t kHandshakeTimeoutUs = 10000;
  static constexpr int kHandshakePolls = 100000;

  // `regs` is this cell, `filter_regs` CAN1's (the same object for CAN1).
  BxCanController(Regs* regs, Regs* filter_regs, BxCanPlatform* platform, const BxCanConfig& config)
      : regs_(regs), filter_regs_(filter_regs), platform_(platform), config_(config) {}

  void Attach(Bus* bus) { bus_ = bus; }

  // Sleep or normal mode to normal mode, configured: kOk, or kTimeout when an acknowledge never
  // came (no clock to the cell, a bus held dominant, an emulator without the cell).
  Status Start() {
    std::uint32_t mcr = bxcan::kMcrInrq | bxcan::kMcrRflm;  // SLEEP = 0 in the same write
    if constexpr (kDefect != BxCanDefect::kPriorityOrder) mcr |= bxcan::kMcrTxfp;
    regs_->Write(bxcan::kMcr, mcr);
    if (!WaitMsr(bxcan::kMsrInak | bxcan::kMsrSlak, bxcan::kMsrInak)) return Status::kTimeout;
    regs_->Write(bxcan::kBtr, config_.btr);
    const Status filters = ConfigureFilters(nullptr, 0);
    if (filters != Status::kOk) return filters;
    regs_->Write(bxcan::kIer, bxcan::kIerTmeie | bxcan::IerFmpie(0) | bxcan::IerFovie(0) |
                                  bxcan::IerFmpie(1) | bxcan::IerFovie(1) | bxcan::kIerEwgie |
                                  bxcan::kIerEpvie | bxcan::kIerBofie | bxcan::kIerErrie);
    regs_->Write(bxcan::kMcr, mcr & ~bxcan::kMcrInrq);
    // Normal mode after 11 recessive bits: never on a bus held dominant.
    if (!WaitMsr(bxcan::kMsrInak | bxcan::kMsrSlak, 0)) return Status::kTimeout;
    return Status::kOk;
  }

  // The four handlers (one priority, as the contract asks).
  void OnTxIsr() {
    const std::uint32_t tsr = regs_->Read(bxcan::kTsr);
    for (int n = 0; n < bxcan::kMailboxes; ++n) {
      if ((tsr & bxcan::TsrRqcp(n)) == 0) continue;
      if ((tsr & bxcan::TsrTxok(n)) == 0) ++tx_not_ok_;  // aborted, or NART's single attempt
      regs_->Write(bxcan::kTsr, bxcan::TsrRqcp(n));      // clears RQCP, TXOK, ALST, TERR of n
    }
    if (bus_ != nullptr) bus_->OnTransmitCompleteIsr();
  }
  void OnRxIsr(int fifo) {
    const std::uint32_t rfr = bxcan::Rfr(fifo);
    std::uint32_t status = regs_->Read(rfr);
    if ((status & bxcan::kRfrFovr) != 0) {
      ++fifo_overruns_;
      regs_->Write(rfr, bxcan::kRfrFovr);
      if (bus_ != nullptr) bus_->OnReceiveOverrunIsr();
    }
    for (int k = 0; k < bxcan::kFifoDepth && (status & bxcan::kRfrFmp) != 0; ++k) {
      if (bus_ != nullptr) bus_->OnReceiveIsr(ReadFifo(fifo));
      if constexpr (kDefect != BxCanDefect::kFifoNotReleased) regs_->Write(rfr, bxcan::kRfrRfom);
      status = regs_->Read(rfr);
    }
    if ((status & bxcan::kRfrFull) != 0) regs_->Write(rfr, bxcan::kRfrFull);
  }
  void OnSceIsr() {
    const std::uint32_t esr = regs_->Read(bxcan::kEsr);
    regs_->Write(bxcan::kMsr, bxcan::kMsrErri);
    const bool passive = (esr & bxcan::kEsrEpvf) != 0;
    if ((esr & (bxcan::kEsrEwgf | bxcan::kEsrEpvf)) != 0) ++error_events_;
    if (passive && !error_passive_ && bus_ != nullptr) bus_->OnErrorIsr();
    error_passive_ = passive;
    if ((esr & bxcan::kEsrBoff) != 0 && !bus_off_reported_) {
      ++bus_off_events_;
      if constexpr (kDefect != BxCanDefect::kBusOffHidden) {
        bus_off_reported_ = true;
        if (bus_ != nullptr) bus_->OnBusOffIsr();
      }
    }
  }

  Status Transmit(const CanFrame& frame) override {
    if ((regs_->Read(bxcan::kEsr) & bxcan::kEsrBoff) != 0 && bus_off_reported_) {
      return Status::kBusOff;
    }
    const std::uint32_t tsr = regs_->Read(bxcan::kTsr);
    if ((tsr & bxcan::kTsrTmeAll) == 0) return Status::kUnavailable;
    const int n = static_cast<int>((tsr >> bxcan::kTsrCodeShift) & 3U);  // a free one
    const std::uint32_t box = bxcan::TxMailbox(n);
    std::uint32_t ir = frame.extended ? (frame.id << bxcan::kIrExidShift) | bxcan::kIrIde
                                      : frame.id << bxcan::kIrStidShift;
    if (frame.remote) ir |= bxcan::kIrRtr;
    regs_->Write(box, ir);
    regs_->Write(box + 4, frame.dlc);
    regs_->Write(box + 8, PackWord(frame, 0));
    regs_->Write(box + 12, PackWord(frame, 4));
    regs_->Write(box, ir | bxcan::kIrTxrq);
    return Status::kOk;
  }
  bool TransmitIdle() const override {
    return (regs_->Read(bxcan::kTsr) & bxcan::kTsrTmeAll) == bxcan::kTsrTmeAll;
  }
  // TXFP is set at Start; this reports what the cell was told.
  bool RequestFifoTransmitOrder() override {
    if constexpr (kDefect == BxCanDefect::kPriorityOrder) return true;  // the lie under test
    return (regs_->Read(bxcan::kMcr) & bxcan::kMcrTxfp) != 0;
  }
  int AbortPendingTransmissions() override {
    const std::uint32_t tsr = regs_->Read(bxcan::kTsr);
    std::uint32_t abort = 0;
    int count = 0;
    for (int n = 0; n < bxcan::kMailboxes; ++n) {
      if ((tsr & bxcan::TsrTme(n)) != 0) continue;
      abort |= bxcan::TsrAbrq(n);
      ++count;
    }
    if (abort != 0) regs_->Write(bxcan::kTsr, abort);  // rs bits; zeros leave the flags alone
    return count;
  }

  // One 32-bit ID + mask bank per filter (the RTR bit is a don't-care, IDE must match); count 0:
  // one bank with a zero mask. Reception of both cells pauses while FINIT is set (the block is
  // shared), so the firmware sets its filters once, before the loop starts.
  Status ConfigureFilters(const CanFilter* filters, int count) override {
    const int banks = config_.owns_filter_block ? config_.can2_start_bank
                                                : bxcan::kFilterBanks - config_.can2_start_bank;
    if (count < 0 || count > banks || count > CanBus::kMaxFilters) {
      return Status::kCapacityExceeded;
    }
    const int used = count == 0 ? 1 : count;
    const std::uint32_t mine = ((1U << used) - 1U) << config_.first_bank;
    const std::uint32_t all = ((1U << banks) - 1U) << config_.first_bank;
    std::uint32_t fmr = filter_regs_->Read(bxcan::kFmr) | bxcan::kFmrFinit;
    if (config_.owns_filter_block) {
      fmr = (fmr & ~bxcan::kFmrCan2sbMask) | static_cast<std::uint32_t>(config_.can2_start_bank)
                                                 << bxcan::kFmrCan2sbShift;
    }
    filter_regs_->Write(bxcan::kFmr, fmr);
    filter_regs_->Write(bxcan::kFa1r, filter_regs_->Read(bxcan::kFa1r) & ~all);
    filter_regs_->Write(bxcan::kFm1r, filter_regs_->Read(bxcan::kFm1r) & ~all);  // mask mode
    filter_regs_->Write(bxcan::kFs1r, filter_regs_->Read(bxcan::kFs1r) | all);   // 32-bit
    std::uint32_t fifo1 = 0;
    for (int i = 0; i < used; ++i) {
      const int bank = config_.first_bank + i;
      std::uint32_t id = 0;
      std::uint32_t mask = 0;
      if (count != 0) {
        const CanFilter& f = filters[i];
        const std::uint32_t shift = f.extended ? bxcan::kIrExidShift : bxcan::kIrStidShift;
        id = f.id << shift | (f.extended ? bxcan::kIrIde : 0U);
        mask = f.mask << shift | bxcan::kIrIde;
      }
      filter_regs_->Write(bxcan::FilterRegister(bank, 0), id);
      filter_regs_->Write(bxcan::FilterRegister(bank, 1), mask);
      fifo1 |= (i % 2 == 1 ? 1U : 0U) << bank;
    }
    filter_regs_->Write(bxcan::kFfa1r, (filter_regs_->Read(bxcan::kFfa1r) & ~all) | fifo1);
    filter_regs_->Write(bxcan::kFa1r, filter_regs_->Read(bxcan::kFa1r) | mine);
    filter_regs_->Write(bxcan::kFmr, fmr & ~bxcan::kFmrFinit);
    return Status::kOk;
  }

  std::uint32_t MaskInterrupts() override {
    const std::uint32_t previous = platform_->MaskInterrupts();
    if (bus_off_reported_ && (regs_->Read(bxcan::kEsr) & bxcan::kEsrBoff) == 0) {
      bus_off_reported_ = false;  // back on the bus: the cell says so only through BOFF
      if (bus_ != nullptr) bus_->OnBusRecoveredIsr();
    }
    return previous;
  }
  void UnmaskInterrupts(std::uint32_t previous) override { platform_->UnmaskInterrupts(previous); }
  void WaitForInterrupt(std::uint64_t deadline_us) override {
    platform_->WaitForInterrupt(deadline_us);
  }

  // ABOM = 0: an init-mode round trip starts the 128 x 11 recessive bits; the driver does not
  // wait for them (1.4 ms at 1 Mbit/s), the next masked section sees BOFF clear.
  void RequestBusOffRecovery() override {
    if ((regs_->Read(bxcan::kEsr) & bxcan::kEsrBoff) == 0) return;
    const std::uint32_t mcr = regs_->Read(bxcan::kMcr);
    regs_->Write(bxcan::kMcr, mcr | bxcan::kMcrInrq);
    const bool entered = WaitMsr(bxcan::kMsrInak, bxcan::kMsrInak);
    regs_->Write(bxcan::kMcr, mcr & ~bxcan::kMcrInrq);
    recovery_starts_ += entered ? 1U : 0U;
  }

  // The error counters (ESR.TEC is the low byte of the 9-bit counter; REC).
  std::uint32_t tec() const { return (regs_->Read(bxcan::kEsr) >> bxcan::kEsrTecShift) & 0xFFU; }
  std::uint32_t rec() const { return (regs_->Read(bxcan::kEsr) >> bxcan::kEsrRecShift) & 0xFFU; }
  bool error_passive() const { return (regs_->Read(bxcan::kEsr) & bxcan::kEsrEpvf) != 0; }
  bool bus_off() const { return (regs_->Read(bxcan::kEsr) & bxcan::kEsrBoff) != 0; }
  std::uint32_t fifo_overruns() const { return fifo_overruns_; }
  std::uint32_t bus_off_events() const { return bus_off_events_; }
  std::uint32_t error_events() const { return error_events_; }
  std::uint32_t handshake_timeouts() const { return handshake_timeouts_; }
  std::uint32_t recovery_starts() const { return recovery_starts_; }
  std::uint32_t tx_not_ok() const { return tx_not_ok_; }

 private:
  bool WaitMsr(std::uint32_t mask, std::uint32_t expected) {
    const std::uint64_t deadline_us = platform_->NowMicros() + kHandshakeTimeoutUs;
    for (int poll = 0; poll < kHandshakePolls; ++poll) {
      if ((regs_->Read(bxcan::kMsr) & mask) == expected) return true;
      if (platform_->NowMicros() >= deadline_us) break;
      platform_->Relax();
    }
    ++handshake_timeouts_;
    return false;
  }

  CanFrame ReadFifo(int fifo) const {
    const std::uint32_t box = bxcan::RxFifo(fifo);
    const std::uint32_t ir = regs_->Read(box);
    const std::uint32_t dt = regs_->Read(box + 4);
    const std::uint32_t lo = regs_->Read(box + 8);
    const std::uint32_t hi = regs_->Read(box + 12);
    CanFrame frame;
    frame.extended = (ir & bxcan::kIrIde) != 0;
    frame.remote = (ir & bxcan::kIrRtr) != 0;
    frame.id = frame.extended ? ir >> bxcan::kIrExidShift : ir >> bxcan::kIrStidShift;
    const std::uint32_t dlc = dt & 0xFU;
    frame.dlc = static_cast<std::uint8_t>(dlc > 8 ? 8 : dlc);  // 9..15 mean 8 bytes
    for (int k = 0; k < 4; ++k) {
      frame.data[k] = static_cast<std::uint8_t>(lo >> (8 * k));
      frame.data[4 + k] = static_cast<std::uint8_t>(hi >> (8 * k));
    }
    frame.timestamp_ns = platform_->NowMicros() * 1000U;
    return frame;
  }

  static std::uint32_t PackWord(const CanFrame& frame, int first) {
    std::uint32_t word = 0;
    for (int k = 0; k < 4; ++k) {
      word |= static_cast<std::uint32_t>(frame.data[first + k]) << (8 * k);
    }
    return word;
  }

  Regs* regs_;
  Regs* filter_regs_;
  BxCanPlatform* platform_;
  BxCanConfig config_;
  Bus* bus_ = nullptr;
  bool bus_off_reported_ = false;  // the handlers and the masked loop only
  bool error_passive_ = false;
  std::uint32_t fifo_overruns_ = 0;
  std::uint32_t bus_off_events_ = 0;
  std::uint32_t error_events_ = 0;
  std::uint32_t handshake_timeouts_ = 0;
  std::uint32_t recovery_starts_ = 0;
  std::uint32_t tx_not_ok_ = 0;
};

}  // namespace exo::hal
