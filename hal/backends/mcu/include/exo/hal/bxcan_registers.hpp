// SPDX-License-Identifier: MIT
// The bxCAN cell of the STM32F4 (RM0090 rev 21, chapter 32): register offsets, the bits a driver
// uses, and the bit timing computed at compile time from the APB1 clock. The driver reaches the
// registers through a Regs type with Read(offset) and Write(offset, value), 32-bit words only:
// MmioBxCan on the silicon, the register model (hal/testing/bxcan_model.hpp) on the host.
#pragma once

#include <cstdint>

namespace exo::hal::bxcan {

// Offsets [bytes] from the cell's base (CAN1 0x40006400, CAN2 0x40006800).
inline constexpr std::uint32_t kMcr = 0x000;
inline constexpr std::uint32_t kMsr = 0x004;
inline constexpr std::uint32_t kTsr = 0x008;
inline constexpr std::uint32_t kRf0r = 0x00C;  // RF1R at +4
inline constexpr std::uint32_t kIer = 0x014;
inline constexpr std::uint32_t kEsr = 0x018;
inline constexpr std::uint32_t kBtr = 0x01C;
inline constexpr std::uint32_t kTxMailbox = 0x180;  // + 0x10 n: TIR, TDTR, TDLR, TDHR
inline constexpr std::uint32_t kRxFifo = 0x1B0;     // + 0x10 f: RIR, RDTR, RDLR, RDHR
// The filter block exists in CAN1's cell only; CAN2's banks are CAN1's from CAN2SB up.
inline constexpr std::uint32_t kFmr = 0x200;
inline constexpr std::uint32_t kFm1r = 0x204;
inline constexpr std::uint32_t kFs1r = 0x20C;
inline constexpr std::uint32_t kFfa1r = 0x214;
inline constexpr std::uint32_t kFa1r = 0x21C;
inline constexpr std::uint32_t kFilterBank = 0x240;  // + 8 i: FiR1, FiR2
inline constexpr int kFilterBanks = 28;
inline constexpr int kMailboxes = 3;
inline constexpr int kFifoDepth = 3;

constexpr std::uint32_t TxMailbox(int n) {
  return kTxMailbox + 0x10U * static_cast<std::uint32_t>(n);
}
constexpr std::uint32_t RxFifo(int f) {
  return kRxFifo + 0x10U * static_cast<std::uint32_t>(f);
}
constexpr std::uint32_t Rfr(int f) {
  return kRf0r + 4U * static_cast<std::uint32_t>(f);
}
constexpr std::uint32_t FilterRegister(int bank, int r) {
  return kFilterBank + 8U * static_cast<std::uint32_t>(bank) + 4U * static_cast<std::uint32_t>(r);
}

// MCR
inline constexpr std::uint32_t kMcrInrq = 1U << 0;
inline constexpr std::uint32_t kMcrSleep = 1U << 1;
inline constexpr std::uint32_t kMcrTxfp = 1U << 2;
inline constexpr std::uint32_t kMcrRflm = 1U << 3;
inline constexpr std::uint32_t kMcrNart = 1U << 4;
inline constexpr std::uint32_t kMcrAwum = 1U << 5;
inline constexpr std::uint32_t kMcrAbom = 1U << 6;
inline constexpr std::uint32_t kMcrTtcm = 1U << 7;
inline constexpr std::uint32_t kMcrReset = 1U << 15;
inline constexpr std::uint32_t kMcrDbf = 1U << 16;
// MSR
inline constexpr std::uint32_t kMsrInak = 1U << 0;
inline constexpr std::uint32_t kMsrSlak = 1U << 1;
inline constexpr std::uint32_t kMsrErri = 1U << 2;
inline constexpr std::uint32_t kMsrWkui = 1U << 3;
inline constexpr std::uint32_t kMsrSlaki = 1U << 4;
inline constexpr std::uint32_t kMsrTxm = 1U << 8;
inline constexpr std::uint32_t kMsrRxm = 1U << 9;
inline constexpr std::uint32_t kMsrSamp = 1U << 10;
inline constexpr std::uint32_t kMsrRx = 1U << 11;
// TSR: mailbox n's flags at 8 n, then the shared fields.
constexpr std::uint32_t TsrRqcp(int n) {
  return 1U << (8 * n);
}
constexpr std::uint32_t TsrTxok(int n) {
  return 2U << (8 * n);
}
constexpr std::uint32_t TsrAlst(int n) {
  return 4U << (8 * n);
}
constexpr std::uint32_t TsrTerr(int n) {
  return 8U << (8 * n);
}
constexpr std::uint32_t TsrAbrq(int n) {
  return 0x80U << (8 * n);
}
constexpr std::uint32_t TsrTme(int n) {
  return 1U << (26 + n);
}
constexpr std::uint32_t TsrLow(int n) {
  return 1U << (29 + n);
}
inline constexpr std::uint32_t kTsrCodeShift = 24;
inline constexpr std::uint32_t kTsrTmeAll = 7U << 26;
// RFxR
inline constexpr std::uint32_t kRfrFmp = 3U;
inline constexpr std::uint32_t kRfrFull = 1U << 3;
inline constexpr std::uint32_t kRfrFovr = 1U << 4;
inline constexpr std::uint32_t kRfrRfom = 1U << 5;
// IER
inline constexpr std::uint32_t kIerTmeie = 1U << 0;
constexpr std::uint32_t IerFmpie(int f) {
  return 1U << (1 + 3 * f);
}
constexpr std::uint32_t IerFfie(int f) {
  return 1U << (2 + 3 * f);
}
constexpr std::uint32_t IerFovie(int f) {
  return 1U << (3 + 3 * f);
}
inline constexpr std::uint32_t kIerEwgie = 1U << 8;
inline constexpr std::uint32_t kIerEpvie = 1U << 9;
inline constexpr std::uint32_t kIerBofie = 1U << 10;
inline constexpr std::uint32_t kIerLecie = 1U << 11;
inline constexpr std::uint32_t kIerErrie = 1U << 15;
inline constexpr std::uint32_t kIerWkuie = 1U << 16;
inline constexpr std::uint32_t kIerSlkie = 1U << 17;
// ESR
inline constexpr std::uint32_t kEsrEwgf = 1U << 0;
inline constexpr std::uint32_t kEsrEpvf = 1U << 1;
inline constexpr std::uint32_t kEsrBoff = 1U << 2;
inline constexpr std::uint32_t kEsrLecShift = 4;
inline constexpr std::uint32_t kEsrTecShift = 16;
inline constexpr std::uint32_t kEsrRecShift = 24;
// TIR / RIR: a 29-bit ID fills bits 31:3, an 11-bit one bits 31:21.
inline constexpr std::uint32_t kIrTxrq = 1U << 0;
inline constexpr std::uint32_t kIrRtr = 1U << 1;
inline constexpr std::uint32_t kIrIde = 1U << 2;
inline constexpr std::uint32_t kIrStidShift = 21;
inline constexpr std::uint32_t kIrExidShift = 3;
// FMR
inline constexpr std::uint32_t kFmrFinit = 1U << 0;
inline constexpr std::uint32_t kFmrCan2sbShift = 8;
inline constexpr std::uint32_t kFmrCan2sbMask = 0x3FU << 8;

// Bit timing: t_q = (BRP + 1) / f_pclk, bit = (1 + BS1 + BS2) t_q, sample point (1 + BS1) / bit.
struct BitTiming {
  std::uint32_t prescaler = 0;  // 1..1024
  std::uint32_t bs1 = 0;        // 1..16 t_q
  std::uint32_t bs2 = 0;        // 1..8 t_q
  std::uint32_t sjw = 1;        // 1..4 t_q
  constexpr bool valid() const { return prescaler != 0; }
  constexpr std::uint32_t quanta() const { return 1 + bs1 + bs2; }
  constexpr std::uint32_t sample_permille() const { return 1000U * (1 + bs1) / quanta(); }
  constexpr std::uint32_t Btr() const {
    return (prescaler - 1) | (bs1 - 1) << 16 | (bs2 - 1) << 20 | (sjw - 1) << 24;
  }
};

// The exact bit rate with the sample point nearest `target_permille` (CiA 301 recommends 875),
// the finer time quantum on a tie (more resynchronisation steps). Invalid when no prescaler
// divides the clock into 4..25 quanta a bit.
constexpr BitTiming ComputeBitTiming(std::uint32_t pclk_hz, std::uint32_t bitrate_bps,
                                     std::uint32_t target_permille = 875) {
  BitTiming best{};
  std::uint32_t best_error = ~0U;
  for (std::uint32_t prescaler = 1; prescaler <= 1024; ++prescaler) {
    if (pclk_hz % (prescaler * bitrate_bps) != 0) continue;
    const std::uint32_t quanta = pclk_hz / (prescaler * bitrate_bps);
    if (quanta < 4 || quanta > 25) continue;
    for (std::uint32_t bs2 = 1; bs2 <= 8; ++bs2) {
      const std::uint32_t bs1 = quanta - 1 - bs2;
      if (bs1 < 1 || bs1 > 16) continue;
      const BitTiming t{prescaler, bs1, bs2, 1};
      const std::uint32_t sp = t.sample_permille();
      const std::uint32_t error =
          sp > target_permille ? sp - target_permille : target_permille - sp;
      if (error < best_error) {  // ascending prescaler: a tie keeps the finer quantum
        best_error = error;
        best = t;
      }
    }
  }
  return best;
}

// The silicon: volatile word accesses at the cell's base address.
class MmioBxCan {
 public:
  explicit constexpr MmioBxCan(std::uintptr_t base) : base_(base) {}
  std::uint32_t Read(std::uint32_t offset) const {
    return *reinterpret_cast<volatile const std::uint32_t*>(base_ + offset);
  }
  void Write(std::uint32_t offset, std::uint32_t value) const {
    *reinterpret_cast<volatile std::uint32_t*>(base_ + offset) = value;
  }

 private:
  std::uintptr_t base_;
};

inline constexpr std::uintptr_t kCan1Base = 0x40006400;
inline constexpr std::uintptr_t kCan2Base = 0x40006800;

}  // namespace exo::hal::bxcan
