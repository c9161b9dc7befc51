// SPDX-License-Identifier: MIT
// The bxCAN register model against RM0090's sequences (chapter 32): reset values, the INRQ/INAK
// and SLEEP/SLAK handshakes, mailboxes (TME, TXRQ, RQCP/TXOK, CODE, LOW, abort) and their order
// by identifier or by request (TXFP), the receive FIFOs (FMP, FULL, FOVR, RFLM, RFOM), the
// write-1-to-clear trap, filters, error counters, bus-off and its 128 x 11-bit recovery, the
// interrupt lines. Registers are driven directly, as a driver would.
#include <catch2/catch.hpp>

#include "exo/hal/testing/bxcan_wire.hpp"

namespace bx = exo::hal::bxcan;
using exo::hal::VirtualClock;
using exo::hal::testing::BxCanModel;
using exo::hal::testing::BxCanWire;

namespace {

constexpr std::uint32_t kBtr1M = 0x001A0002;  // 1 Mbit/s at 42 MHz

struct Bench {
  VirtualClock clock;
  BxCanWire wire{&clock};
  BxCanModel a, b;
  Bench() {
    wire.Attach(&a);
    wire.Attach(&b);
  }
  void Run(std::uint64_t us) { wire.Run(clock.NowMicros() + us); }
};

// Sleep -> init -> normal, as a driver starts the cell; `mcr` holds the options (TXFP, RFLM...).
void Start(Bench& bench, BxCanModel& cell, std::uint32_t mcr = 0) {
  cell.Write(bx::kMcr, bx::kMcrInrq | mcr);
  REQUIRE((cell.Read(bx::kMsr) & (bx::kMsrInak | bx::kMsrSlak)) == bx::kMsrInak);
  cell.Write(bx::kBtr, kBtr1M);
  cell.Write(bx::kMcr, mcr);
  bench.Run(11);
  REQUIRE((cell.Read(bx::kMsr) & (bx::kMsrInak | bx::kMsrSlak)) == 0);
}

// Accept-all: bank 0, 32-bit mask 0, FIFO 0.
void AcceptAll(BxCanModel& can1) {
  can1.Write(bx::kFmr, can1.Read(bx::kFmr) | bx::kFmrFinit);
  can1.Write(bx::kFs1r, 1);
  can1.Write(bx::FilterRegister(0, 0), 0);
  can1.Write(bx::FilterRegister(0, 1), 0);
  can1.Write(bx::kFa1r, 1);
  can1.Write(bx::kFmr, can1.Read(bx::kFmr) & ~bx::kFmrFinit);
}

void Load(BxCanModel& cell, int box, std::uint32_t id, std::uint8_t byte0) {
  cell.Write(bx::TxMailbox(box), id << bx::kIrStidShift);
  cell.Write(bx::TxMailbox(box) + 4, 1);
  cell.Write(bx::TxMailbox(box) + 8, byte0);
  cell.Write(bx::TxMailbox(box) + 12, 0);
}
void Request(BxCanModel& cell, int box) {
  cell.Write(bx::TxMailbox(box), cell.Read(bx::TxMailbox(box)) | bx::kIrTxrq);
}
// Pops FIFO f's output mailbox: (ID, byte 0).
std::pair<std::uint32_t, std::uint32_t> Pop(BxCanModel& cell, int f) {
  const std::pair<std::uint32_t, std::uint32_t> m{cell.Read(bx::RxFifo(f)) >> bx::kIrStidShift,
                                                  cell.Read(bx::RxFifo(f) + 8) & 0xFF};
  cell.Write(bx::Rfr(f), bx::kRfrRfom);
  return m;
}

}  // namespace

TEST_CASE("bxCAN model: reset values (RM0090 32.9)", "[unit][can][bxcan]") {
  BxCanModel cell;
  CHECK(cell.Read(bx::kMcr) == 0x00010002);
  CHECK(cell.Read(bx::kMsr) == 0x00000C02);
  CHECK(cell.Read(bx::kTsr) == 0x1C000000);
  CHECK(cell.Read(bx::kRf0r) == 0);
  CHECK(cell.Read(bx::Rfr(1)) == 0);
  CHECK(cell.Read(bx::kIer) == 0);
  CHECK(cell.Read(bx::kEsr) == 0);
  CHECK(cell.Read(bx::kBtr) == 0x01230000);
  CHECK(cell.Read(bx::kFmr) == 0x2A1C0E01);
  CHECK((cell.Read(bx::TxMailbox(0)) & bx::kIrTxrq) == 0);
  CHECK(!cell.AnyLine());
}

TEST_CASE("bxCAN model: the init and sleep handshakes", "[unit][can][bxcan]") {
  Bench bench;
  BxCanModel& cell = bench.a;
  SECTION("INRQ with SLEEP still set stays asleep; INRQ alone enters init at once") {
    cell.Write(bx::kMcr, bx::kMcrInrq | bx::kMcrSleep);
    CHECK((cell.Read(bx::kMsr) & 3U) == bx::kMsrSlak);
    cell.Write(bx::kMcr, bx::kMcrInrq);
    CHECK((cell.Read(bx::kMsr) & 3U) == bx::kMsrInak);
  }
  SECTION("BTR is written only in init mode") {
    cell.Write(bx::kBtr, kBtr1M);
    CHECK(cell.Read(bx::kBtr) == 0x01230000);
    cell.Write(bx::kMcr, bx::kMcrInrq);
    cell.Write(bx::kBtr, kBtr1M | 0x0C000000U);  // reserved bits stay 0
    CHECK(cell.Read(bx::kBtr) == kBtr1M);
  }
  SECTION("leaving init waits for 11 recessive bits, forever on a bus held dominant") {
    cell.Write(bx::kMcr, bx::kMcrInrq);
    cell.Write(bx::kBtr, kBtr1M);
    cell.Write(bx::kMcr, 0);
    bench.Run(10);
    CHECK((cell.Read(bx::kMsr) & bx::kMsrInak) != 0);  // 10 us: not yet
    bench.Run(1);
    CHECK((cell.Read(bx::kMsr) & bx::kMsrInak) == 0);
    cell.Write(bx::kMcr, bx::kMcrInrq);
    CHECK((cell.Read(bx::kMsr) & bx::kMsrInak) != 0);
    bench.wire.SetDominant(true);
    cell.Write(bx::kMcr, 0);
    bench.Run(10000);
    CHECK((cell.Read(bx::kMsr) & bx::kMsrInak) != 0);
  }
  SECTION("init mode is entered after the frame on the wire, not during it") {
    Start(bench, bench.a);
    Start(bench, bench.b);
    AcceptAll(bench.b);
    Load(bench.a, 0, 0x123, 0);
    Request(bench.a, 0);
    bench.Run(5);  // the frame is on the wire (55 bits)
    CHECK((bench.a.Read(bx::kMsr) & bx::kMsrTxm) != 0);
    bench.a.Write(bx::kMcr, bx::kMcrInrq);
    CHECK((bench.a.Read(bx::kMsr) & bx::kMsrInak) == 0);
    bench.Run(60);
    CHECK((bench.a.Read(bx::kMsr) & bx::kMsrInak) != 0);
    CHECK((bench.a.Read(bx::kTsr) & bx::TsrTxok(0)) != 0);
  }
  SECTION("sleep: SLAKI with SLKIE, WKUI on a start of frame, AWUM wakes the cell") {
    Start(bench, bench.b);
    cell.Write(bx::kIer, bx::kIerSlkie | bx::kIerWkuie);
    cell.Write(bx::kMcr, bx::kMcrInrq);
    cell.Write(bx::kBtr, kBtr1M);
    cell.Write(bx::kMcr, bx::kMcrSleep | bx::kMcrAwum);
    CHECK((cell.Read(bx::kMsr) & (bx::kMsrSlak | bx::kMsrSlaki)) == (bx::kMsrSlak | bx::kMsrSlaki));
    CHECK(cell.SceLine());
    cell.Write(bx::kMsr, bx::kMsrSlaki);
    CHECK(!cell.SceLine());
    Load(bench.b, 0, 0x10, 0);
    Request(bench.b, 0);
    bench.Run(100);
    CHECK((cell.Read(bx::kMsr) & bx::kMsrWkui) != 0);
    CHECK((cell.Read(bx::kMcr) & bx::kMcrSleep) == 0);  // AWUM cleared it
    CHECK((cell.Read(bx::kMsr) & bx::kMsrSlak) == 0);   // awake after 11 recessive bits
  }
  SECTION("MCR.RESET forces the reset values back") {
    Start(bench, cell, bx::kMcrTxfp);
    cell.Write(bx::kIer, 0x3);
    cell.Write(bx::kMcr, bx::kMcrReset);
    CHECK(cell.Read(bx::kMcr) == 0x00010002);
    CHECK(cell.Read(bx::kMsr) == 0x00000C02);
    CHECK(cell.Read(bx::kIer) == 0);
    CHECK(cell.Read(bx::kBtr) == 0x01230000);
  }
}

TEST_CASE("bxCAN model: mailboxes, their order, CODE and LOW, abort", "[unit][can][bxcan]") {
  Bench bench;
  const bool txfp = GENERATE(false, true);
  INFO((txfp ? "TXFP = 1" : "TXFP = 0"));
  Start(bench, bench.a, txfp ? bx::kMcrTxfp : 0U);
  Start(bench, bench.b);
  AcceptAll(bench.b);
  bench.b.Write(bx::kFmr, bench.b.Read(bx::kFmr) | bx::kFmrFinit);  // hold reception off
  const std::uint32_t ids[3] = {0x300, 0x100, 0x300};
  for (int n = 0; n < 3; ++n) Load(bench.a, n, ids[n], static_cast<std::uint8_t>(n));
  Request(bench.a, 0);
  CHECK((bench.a.Read(bx::kTsr) & bx::kTsrTmeAll) == (bx::TsrTme(1) | bx::TsrTme(2)));
  CHECK(((bench.a.Read(bx::kTsr) >> 24) & 3U) == 1);  // CODE: the next free mailbox
  CHECK((bench.a.Read(bx::kTsr) & (7U << 29)) == 0);  // one pending: no LOW
  // A pending mailbox is write-protected.
  bench.a.Write(bx::TxMailbox(0) + 8, 0x77);
  CHECK((bench.a.Read(bx::TxMailbox(0) + 8) & 0xFF) == 0);
  Request(bench.a, 1);
  Request(bench.a, 2);
  const std::uint32_t tsr = bench.a.Read(bx::kTsr);
  CHECK((tsr & bx::kTsrTmeAll) == 0);
  // All pending: CODE and LOW name the one that leaves last.
  const int last = txfp ? 2 : 2;  // by request: 2; by ID 0x300 twice, the higher mailbox last
  CHECK(((tsr >> 24) & 3U) == static_cast<std::uint32_t>(last));
  CHECK((tsr & (7U << 29)) == bx::TsrLow(last));
  // The order on the wire: FIFO 0 of the receiver shows it (reception on again).
  bench.b.Write(bx::kFmr, bench.b.Read(bx::kFmr) & ~bx::kFmrFinit);
  bench.Run(1000);
  CHECK(bench.a.Read(bx::kTsr) == (bx::kTsrTmeAll | 0x00030303U));  // RQCP, TXOK of each
  const auto first = Pop(bench.b, 0);
  const auto second = Pop(bench.b, 0);
  const auto third = Pop(bench.b, 0);
  if (txfp) {
    CHECK(first.second == 0);
    CHECK(second.second == 1);
    CHECK(third.second == 2);
  } else {
    CHECK(first.first == 0x100);  // the lowest ID first, then the lower mailbox
    CHECK(second.second == 0);
    CHECK(third.second == 2);
  }
  // RQCP written 1 clears TXOK with it; writing 0 elsewhere leaves the other flags.
  bench.a.Write(bx::kTsr, bx::TsrRqcp(1));
  CHECK((bench.a.Read(bx::kTsr) & 0x00FFFFFFU) == 0x00030003U);
  // Abort of a pending mailbox empties it at once: RQCP = 1, TXOK = 0.
  bench.b.Write(bx::kMcr, bx::kMcrInrq);  // nobody acknowledges now: the frame stays pending
  Load(bench.a, 1, 0x55, 0);
  Request(bench.a, 1);
  bench.Run(2000);
  CHECK((bench.a.Read(bx::kTsr) & bx::TsrTme(1)) == 0);
  CHECK((bench.a.Read(bx::kEsr) & (7U << bx::kEsrLecShift)) == 3U << bx::kEsrLecShift);  // ACK
  bench.a.Write(bx::kTsr, bx::TsrAbrq(1));
  bench.Run(200);
  const std::uint32_t after = bench.a.Read(bx::kTsr);
  CHECK((after & bx::TsrTme(1)) != 0);
  CHECK((after & bx::TsrRqcp(1)) != 0);
  CHECK((after & bx::TsrTxok(1)) == 0);
  CHECK((after & bx::TsrAbrq(1)) == 0);
}

TEST_CASE("bxCAN model: receive FIFOs, overrun, RFLM, release, the rc_w1 trap",
          "[unit][can][bxcan]") {
  Bench bench;
  const bool rflm = GENERATE(false, true);
  INFO((rflm ? "RFLM = 1: the new frame discarded" : "RFLM = 0: the last one overwritten"));
  Start(bench, bench.a, bx::kMcrTxfp);
  Start(bench, bench.b, rflm ? bx::kMcrRflm : 0U);
  AcceptAll(bench.b);
  bench.b.Write(bx::kIer, bx::IerFmpie(0) | bx::IerFovie(0));
  for (int k = 0; k < 4; ++k) {
    Load(bench.a, 0, 0x20, static_cast<std::uint8_t>(k));
    Request(bench.a, 0);
    bench.Run(100);
    CHECK((bench.b.Read(bx::kRf0r) & bx::kRfrFmp) == static_cast<std::uint32_t>(k < 3 ? k + 1 : 3));
  }
  const std::uint32_t rf = bench.b.Read(bx::kRf0r);
  CHECK(rf == (3U | bx::kRfrFull | bx::kRfrFovr));
  CHECK(bench.b.RxLine(0));
  CHECK((bench.b.Read(bx::RxFifo(0) + 4) & 0xFU) == 1);  // DLC; FMI 0
  // The trap: RF0R |= RFOM writes FULL and FOVR back as ones and clears them.
  bench.b.Write(bx::kRf0r, rf | bx::kRfrRfom);
  CHECK(bench.b.Read(bx::kRf0r) == 2U);
  CHECK((bench.b.Read(bx::RxFifo(0) + 8) & 0xFF) == 1);  // the next message shows
  CHECK(Pop(bench.b, 0).second == 1);
  CHECK(Pop(bench.b, 0).second == (rflm ? 2U : 3U));
  CHECK(bench.b.Read(bx::kRf0r) == 0);
  CHECK(!bench.b.RxLine(0));
  bench.b.Write(bx::kRf0r, bx::kRfrRfom);  // FMP = 0: no effect
  CHECK(bench.b.Read(bx::kRf0r) == 0);
}

TEST_CASE("bxCAN model: filters, FMI, priority, CAN2 from CAN2SB", "[unit][can][bxcan]") {
  Bench bench;
  BxCanModel can2{&bench.b};
  bench.wire.Attach(&can2);
  Start(bench, bench.a, bx::kMcrTxfp);
  Start(bench, bench.b);
  Start(bench, can2);
  BxCanModel& f = bench.b;  // CAN1: the filter block
  // Writes to FM1R/FS1R/FFA1R are ignored outside filter setup mode.
  f.Write(bx::kFmr, 0x2A1C0E00);
  f.Write(bx::kFs1r, 0xF);
  CHECK(f.Read(bx::kFs1r) == 0);
  f.Write(bx::kFmr, 0x2A1C0E01);
  f.Write(bx::kFmr, (f.Read(bx::kFmr) & ~0x3F00U) | 2U << 8);  // CAN2SB = 2
  f.Write(bx::kFs1r, 0x5);                          // banks 0 and 2 32-bit, bank 1 16-bit
  f.Write(bx::kFm1r, 0x2);                          // bank 1: ID list
  f.Write(bx::kFfa1r, 0x2);                         // bank 1 to FIFO 1
  f.Write(bx::FilterRegister(0, 0), 0x100U << 21);  // bank 0: 32-bit mask, 0x100..0x107
  f.Write(bx::FilterRegister(0, 1), 0x7F8U << 21 | bx::kIrIde);
  f.Write(bx::FilterRegister(1, 0), (0x105U << 5) | (0x109U << 5) << 16);  // 16-bit list
  f.Write(bx::FilterRegister(1, 1), (0x10BU << 5) | (0x10CU << 5) << 16);
  f.Write(bx::FilterRegister(2, 0), 0x200U << 21);  // bank 2 (CAN2's): exactly 0x200
  f.Write(bx::FilterRegister(2, 1), 0x7FFU << 21 | bx::kIrIde);
  f.Write(bx::kFa1r, 0x7);
  f.Write(bx::kFmr, f.Read(bx::kFmr) & ~bx::kFmrFinit);
  // An active bank's FiRx is write-protected outside setup mode.
  f.Write(bx::FilterRegister(0, 0), 0);
  CHECK(f.Read(bx::FilterRegister(0, 0)) == 0x100U << 21);
  const std::uint32_t ids[] = {0x101, 0x109, 0x10C, 0x200, 0x300};
  for (const std::uint32_t id : ids) {
    Load(bench.a, 0, id, 0);
    Request(bench.a, 0);
    bench.Run(100);
  }
  // 0x101 -> bank 0 (FIFO 0, FMI 0); 0x109 and 0x10C -> bank 1's list (FIFO 1, FMI 1 and 3);
  // 0x200 -> CAN2's bank 2; 0x300 nowhere.
  CHECK((f.Read(bx::kRf0r) & 3U) == 1);
  CHECK(((f.Read(bx::RxFifo(0) + 4) >> 8) & 0xFF) == 0);
  CHECK((f.Read(bx::Rfr(1)) & 3U) == 2);
  CHECK(((f.Read(bx::RxFifo(1) + 4) >> 8) & 0xFF) == 1);
  (void)Pop(f, 1);
  CHECK(((f.Read(bx::RxFifo(1) + 4) >> 8) & 0xFF) == 3);
  CHECK((can2.Read(bx::kRf0r) & 3U) == 1);
  CHECK((can2.Read(bx::RxFifo(0)) >> 21) == 0x200);
  CHECK(can2.Read(bx::kFmr) == 0);  // CAN2 has no filter block (what it reads: unverified)
  // 0x105 matches bank 0's mask (rank 32-bit mask) and bank 1's list (16-bit list): 32-bit wins.
  Load(bench.a, 0, 0x105, 0);
  Request(bench.a, 0);
  bench.Run(100);
  CHECK((f.Read(bx::kRf0r) & 3U) == 2);
}

TEST_CASE("bxCAN model: error counters, bus-off, and the 128 x 11 recessive bits",
          "[unit][can][bxcan]") {
  Bench bench;
  Start(bench, bench.a);
  Start(bench, bench.b);
  AcceptAll(bench.b);
  bench.a.Write(bx::kIer, bx::kIerBofie | bx::kIerEpvie | bx::kIerErrie);
  SECTION("alone on the bus, ACK errors stop at error passive (TEC 128), never bus-off") {
    bench.b.Write(bx::kMcr, bx::kMcrInrq);
    Load(bench.a, 0, 0x1, 0);
    Request(bench.a, 0);
    bench.Run(20000);
    CHECK(bench.a.tec() == 128);
    CHECK((bench.a.Read(bx::kEsr) & 7U) == (bx::kEsrEwgf | bx::kEsrEpvf));
    CHECK((bench.a.Read(bx::kMsr) & bx::kMsrErri) != 0);
    CHECK(bench.a.SceLine());
    bench.a.Write(bx::kMsr, bx::kMsrErri);
    CHECK(!bench.a.SceLine());
  }
  SECTION("a bus held dominant: bus-off after 32 attempts, mailboxes still pending") {
    bench.wire.SetDominant(true);
    Load(bench.a, 0, 0x1, 0);
    Request(bench.a, 0);
    bench.Run(20000);
    CHECK(bench.wire.failed_attempts() == 32);
    CHECK((bench.a.Read(bx::kEsr) & bx::kEsrBoff) != 0);
    CHECK((bench.a.Read(bx::kEsr) & (7U << 4)) == 5U << 4);  // LEC: bit dominant error
    CHECK((bench.a.Read(bx::kTsr) & bx::TsrTme(0)) == 0);    // still pending
    bench.wire.SetDominant(false);
    bench.Run(5000);  // ABOM = 0: nothing happens by itself
    CHECK(bench.a.bus_off());
    bench.a.Write(bx::kMcr, bx::kMcrInrq);
    CHECK((bench.a.Read(bx::kMsr) & bx::kMsrInak) != 0);
    bench.a.Write(bx::kMcr, 0);
    bench.Run(11 + 1400);
    CHECK(bench.a.bus_off());  // 1 408 bits not run yet
    bench.Run(10);
    CHECK(!bench.a.bus_off());
    CHECK(bench.a.Read(bx::kEsr) == 5U << 4);  // TEC = REC = 0; LEC as it was
    bench.Run(200);  // the stale frame leaves after the recovery: aborting it is the driver's job
    CHECK((bench.a.Read(bx::kTsr) & bx::TsrTxok(0)) != 0);
    CHECK((bench.b.Read(bx::kRf0r) & 3U) == 1);
  }
  SECTION("ABOM = 1 recovers without the init round trip") {
    bench.a.Write(bx::kMcr, bx::kMcrAbom);
    bench.a.InjectBusOff();
    bench.Run(1400);
    CHECK(bench.a.bus_off());
    bench.Run(20);
    CHECK(!bench.a.bus_off());
  }
}
