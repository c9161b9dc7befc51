// SPDX-License-Identifier: MIT
// The bxCAN filter block (RM0090 sections 32.7.4 and 32.9.4), which only CAN1's cell has: 28
// banks, each one 32-bit or two 16-bit filters, in ID + mask or ID-list mode, assigned to FIFO 0
// or 1; banks below FMR.CAN2SB serve CAN1, the rest CAN2. Write protection as the manual states
// it: FM1R, FS1R and FFA1R only with FINIT = 1, a bank's FiRx only while it is inactive or
// FINIT = 1; a forbidden write is ignored (what the silicon does is not stated).
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/bxcan_registers.hpp"

namespace exo::hal::testing {

class BxCanFilterBlock {
 public:
  static constexpr std::uint32_t kBankMask = (1U << bxcan::kFilterBanks) - 1U;
  static constexpr std::uint32_t kUndefined = 0xA5A5A5A5;  // FiRx are undefined at reset

  BxCanFilterBlock() { Reset(); }
  void Reset() {
    fmr_ = 0x2A1C0E01;  // FINIT = 1, CAN2SB = 14
    fm1r_ = fs1r_ = ffa1r_ = fa1r_ = 0;
    for (auto& bank : fr_) bank = {kUndefined, kUndefined};
  }
  bool finit() const { return (fmr_ & bxcan::kFmrFinit) != 0; }
  int can2_start() const { return static_cast<int>((fmr_ & bxcan::kFmrCan2sbMask) >> 8); }

  std::uint32_t Read(std::uint32_t offset) const {
    switch (offset) {
      case bxcan::kFmr:
        return fmr_;
      case bxcan::kFm1r:
        return fm1r_;
      case bxcan::kFs1r:
        return fs1r_;
      case bxcan::kFfa1r:
        return ffa1r_;
      case bxcan::kFa1r:
        return fa1r_;
      default:
        break;
    }
    if (offset >= bxcan::kFilterBank && offset < bxcan::FilterRegister(bxcan::kFilterBanks, 0)) {
      const std::uint32_t k = (offset - bxcan::kFilterBank) / 4;
      return fr_[k / 2][k % 2];
    }
    return 0;  // reserved
  }
  void Write(std::uint32_t offset, std::uint32_t value) {
    switch (offset) {
      case bxcan::kFmr:
        // CAN2SB only in filter setup mode (unverified: the manual sets it there).
        fmr_ = (fmr_ & 0xFFFFC0FEU) | (value & bxcan::kFmrFinit) |
               (finit() ? value & bxcan::kFmrCan2sbMask : fmr_ & bxcan::kFmrCan2sbMask);
        return;
      case bxcan::kFm1r:
        if (finit()) fm1r_ = value & kBankMask;
        return;
      case bxcan::kFs1r:
        if (finit()) fs1r_ = value & kBankMask;
        return;
      case bxcan::kFfa1r:
        if (finit()) ffa1r_ = value & kBankMask;
        return;
      case bxcan::kFa1r:
        fa1r_ = value & kBankMask;
        return;
      default:
        break;
    }
    if (offset >= bxcan::kFilterBank && offset < bxcan::FilterRegister(bxcan::kFilterBanks, 0)) {
      const std::uint32_t k = (offset - bxcan::kFilterBank) / 4;
      const std::uint32_t bank = k / 2;
      if (finit() || (fa1r_ & (1U << bank)) == 0) fr_[bank][k % 2] = value;
    }
  }

  // The filter that takes a frame with identifier register `ir` (RIxR layout), for the banks
  // [first, end): true with its FIFO and filter match index. Priority (section 32.7.4): 32-bit
  // before 16-bit, ID list before ID + mask, then the lower bank and filter. FMI counts every
  // bank assigned to that FIFO in the cell's range, active or not (Fig. 343); numbering from
  // the cell's first bank (unverified for CAN2).
  bool Match(std::uint32_t ir, int first, int end, int* fifo, int* fmi) const {
    int best_rank = 99;
    std::array<int, 2> next_fmi{0, 0};
    const std::uint32_t ir16 = ((ir >> 21) << 5) | ((ir & bxcan::kIrRtr) << 3) |
                               ((ir & bxcan::kIrIde) << 1) | ((ir >> 18) & 7U);
    for (int bank = first; bank < end; ++bank) {
      const std::uint32_t bit = 1U << bank;
      const int f = (ffa1r_ & bit) != 0 ? 1 : 0;
      const bool scale32 = (fs1r_ & bit) != 0;
      const bool list = (fm1r_ & bit) != 0;
      const int numbers = scale32 ? (list ? 2 : 1) : (list ? 4 : 2);
      const int base = next_fmi[f];
      next_fmi[f] += numbers;
      if ((fa1r_ & bit) == 0) continue;
      const int rank = (scale32 ? 0 : 2) + (list ? 0 : 1);
      if (rank >= best_rank) continue;  // banks ascend: an equal rank found earlier stays first
      const int hit = scale32 ? Match32(ir, fr_[bank], list) : Match16(ir16, fr_[bank], list);
      if (hit < 0) continue;
      best_rank = rank;
      *fifo = f;
      *fmi = base + hit;
    }
    return best_rank != 99;
  }

 private:
  static int Match32(std::uint32_t ir, const std::array<std::uint32_t, 2>& r, bool list) {
    const std::uint32_t frame = ir & ~1U;
    if (list) {
      if (frame == (r[0] & ~1U)) return 0;
      return frame == (r[1] & ~1U) ? 1 : -1;
    }
    return ((frame ^ r[0]) & r[1] & ~1U) == 0 ? 0 : -1;
  }
  static int Match16(std::uint32_t ir16, const std::array<std::uint32_t, 2>& r, bool list) {
    if (list) {
      const std::uint32_t ids[4] = {r[0] & 0xFFFF, r[0] >> 16, r[1] & 0xFFFF, r[1] >> 16};
      for (int k = 0; k < 4; ++k) {
        if (ids[k] == ir16) return k;
      }
      return -1;
    }
    for (int k = 0; k < 2; ++k) {
      if (((ir16 ^ r[k]) & (r[k] >> 16) & 0xFFFF) == 0) return k;
    }
    return -1;
  }

  std::uint32_t fmr_, fm1r_, fs1r_, ffa1r_, fa1r_;
  std::array<std::array<std::uint32_t, 2>, bxcan::kFilterBanks> fr_;
};

}  // namespace exo::hal::testing
