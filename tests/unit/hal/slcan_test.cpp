// SPDX-License-Identifier: MIT
// The SLCAN line format: the Lawicel format's examples encode and decode as written, every frame
// kind and length round-trips, and every malformed line is counted and dropped without losing
// the next one.
#include <catch2/catch.hpp>
#include <string>

#include "exo/hal/slcan_codec.hpp"

using exo::Status;
using exo::hal::CanFrame;
using exo::hal::SlcanDecoder;

namespace {

std::string Encode(const CanFrame& f) {
  char line[exo::hal::kSlcanMaxLine];
  const int n = exo::hal::EncodeSlcan(f, line, sizeof line);
  return std::string(line, static_cast<std::size_t>(n));
}

// Feeds `text`; returns the frames decoded and counts the malformed lines.
std::vector<CanFrame> Decode(SlcanDecoder& decoder, const std::string& text, int* malformed) {
  std::vector<CanFrame> frames;
  for (const char c : text) {
    CanFrame f;
    const Status status = decoder.Feed(c, &f);
    if (status == Status::kOk) frames.push_back(f);
    if (status == Status::kMalformed) ++*malformed;
  }
  return frames;
}

CanFrame Frame(std::uint32_t id, std::uint8_t dlc, bool extended, bool remote,
               std::array<std::uint8_t, 8> data = {}) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.extended = extended;
  f.remote = remote;
  if (!remote) {
    for (int i = 0; i < dlc; ++i)
      f.data[static_cast<std::size_t>(i)] = data[static_cast<std::size_t>(i)];
  }
  return f;
}

bool Same(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.dlc == b.dlc && a.extended == b.extended && a.remote == b.remote &&
         a.data == b.data;
}

}  // namespace

TEST_CASE("SLCAN: the format's own lines encode and decode as written", "[unit][can][hal]") {
  // The Lawicel lines (tests/data/README.md, "SLCAN"): t, T, r, R with 3 or 8 ID digits.
  struct Row {
    CanFrame frame;
    const char* line;
  };
  const Row rows[] = {
      {Frame(0x123, 0, false, false), "t1230\r"},
      {Frame(0x456, 3, false, false, {0x11, 0x22, 0x33}), "t4563112233\r"},
      {Frame(0x7FF, 8, false, false, {0, 1, 2, 3, 0xFC, 0xFD, 0xFE, 0xFF}),
       "t7FF80001020"
       "3FCFDFEFF\r"},
      {Frame(0x12ABCDEF, 2, true, false, {0xAA, 0x55}), "T12ABCDEF2AA55\r"},
      {Frame(0x123, 4, false, true), "r1234\r"},
      {Frame(0x1FFFFFFF, 0, true, true), "R1FFFFFFF0\r"},
  };
  for (const Row& row : rows) {
    INFO(row.line);
    CHECK(Encode(row.frame) == row.line);
    SlcanDecoder decoder;
    int malformed = 0;
    const auto frames = Decode(decoder, row.line, &malformed);
    REQUIRE(frames.size() == 1);
    CHECK(Same(frames[0], row.frame));
    CHECK(malformed == 0);
  }
  // Lower-case digits and the Z1 option's 4-digit timestamp are accepted too.
  SlcanDecoder decoder;
  int malformed = 0;
  const auto frames = Decode(decoder, "t4563112233EA5F\rt4562aBbc\r", &malformed);
  REQUIRE(frames.size() == 2);
  CHECK(Same(frames[0], Frame(0x456, 3, false, false, {0x11, 0x22, 0x33})));
  CHECK(Same(frames[1], Frame(0x456, 2, false, false, {0xAB, 0xBC})));
}

TEST_CASE("SLCAN: every kind, length and ID limit round-trips", "[unit][can][hal]") {
  SlcanDecoder decoder;
  int count = 0;
  for (const bool extended : {false, true}) {
    for (const bool remote : {false, true}) {
      for (const std::uint32_t id : {0U, 1U, 0x7FFU, 0x1FFFFFFFU, 0x12345678U}) {
        if (id > (extended ? exo::hal::kExtendedIdMask : exo::hal::kStandardIdMask)) continue;
        for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
          std::array<std::uint8_t, 8> data{};
          for (int i = 0; i < 8; ++i)
            data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(37 * i + dlc + id);
          const CanFrame f = Frame(id, dlc, extended, remote, data);
          int malformed = 0;
          const auto frames = Decode(decoder, Encode(f), &malformed);
          REQUIRE(frames.size() == 1);
          CHECK(Same(frames[0], f));
          ++count;
        }
      }
    }
  }
  CHECK(count == 2 * (3 * 9 + 5 * 9));  // 3 standard IDs, 5 extended
  CHECK(decoder.malformed() == 0);
}

TEST_CASE("SLCAN: invalid frames do not encode, lines that do not fit are refused",
          "[unit][can][hal]") {
  char line[exo::hal::kSlcanMaxLine];
  CHECK(exo::hal::EncodeSlcan(Frame(0x800, 0, false, false), line, sizeof line) == 0);
  CHECK(exo::hal::EncodeSlcan(Frame(0x20000000, 0, true, false), line, sizeof line) == 0);
  CanFrame nine = Frame(0x1, 0, false, false);
  nine.dlc = 9;
  CHECK(exo::hal::EncodeSlcan(nine, line, sizeof line) == 0);
  CHECK(exo::hal::EncodeSlcan(Frame(0x1, 8, false, false), line, 21) == 0);  // needs 22
  CHECK(exo::hal::EncodeSlcan(Frame(0x1, 8, false, false), line, 22) == 22);
  CHECK(exo::hal::EncodeSlcan(Frame(0x1, 8, true, false), line, sizeof line) == 27);
}

TEST_CASE("SLCAN: a malformed line is counted and dropped, the next one decodes",
          "[unit][can][hal]") {
  const char* bad[] = {
      "x1230",                              // no such kind
      "t12G1FF",                            // not hex
      "t1239",                              // length 9
      "t12311",                             // length 3, one byte
      "t12311223344",                       // length 3, four bytes
      "t8000",                              // an 11-bit ID beyond 0x7FF
      "T200000000",                         // a 29-bit ID beyond 0x1FFFFFFF
      "t12",                                // cut short
      "r12300",                             // a remote frame with data digits
      "t4563112233EA5",                     // a 3-digit timestamp
      "t45631122334455667788990011223344",  // longer than any line
  };
  SlcanDecoder decoder;
  int malformed = 0;
  int n = 0;
  for (const char* line : bad) {
    INFO(line);
    const auto frames = Decode(decoder, std::string(line) + "\rt00111A\r", &malformed);
    ++n;
    CHECK(malformed == n);
    REQUIRE(frames.size() == 1);  // the good line after it
    CHECK(Same(frames[0], Frame(0x001, 1, false, false, {0x1A})));
  }
  CHECK(decoder.malformed() == static_cast<std::uint32_t>(n));
  // Replies are not frames and not errors of the line: a bare \r (OK) and \a (error, counted).
  int none = 0;
  CHECK(Decode(decoder, "\r\a\r", &none).empty());
  CHECK(none == 0);
  CHECK(decoder.error_replies() == 1);
  // \a also ends a half-received line: what follows decodes.
  CHECK(Decode(decoder, "t12\at00111A\r", &none).size() == 1);
}
