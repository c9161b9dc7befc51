// SPDX-License-Identifier: MIT
// The Lawicel SLCAN serial-line format, the framing of the serial CAN transport (a CanController
// on a UART, and the plant's end of the same line): one ASCII line per frame,
//   tIIIL<data>\r        standard data frame: 3 hex digits of ID, length 0-8, 2 hex digits a byte
//   TIIIIIIIIL<data>\r   extended data frame: 8 hex digits of ID
//   rIIIL\r, RIIIIIIIIL\r  remote frames (no data)
// optionally followed, before the \r, by 4 hex digits of timestamp (the `Z1` option, ms), which
// the decoder accepts and ignores. A bare \r (a command's OK) and \a (its error) are replies, not
// frames. Heap-free and bounded: the decoder holds one line of at most kSlcanMaxLine characters.
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/can.hpp"

namespace exo::hal {

// 'T', 8 ID digits, the length, 16 data digits, 4 timestamp digits, '\r'.
inline constexpr int kSlcanMaxLine = 1 + 8 + 1 + 16 + 4 + 1;

// Writes `frame` as one SLCAN line, '\r' included, into out[0, capacity): the line's length, or 0
// if the frame is invalid (DLC > 8, an ID beyond its 11 or 29 bits) or the line does not fit.
inline int EncodeSlcan(const CanFrame& frame, char* out, int capacity) {
  const std::uint32_t limit = frame.extended ? kExtendedIdMask : kStandardIdMask;
  if (frame.dlc > 8 || frame.id > limit) return 0;
  const int id_digits = frame.extended ? 8 : 3;
  const int data_digits = frame.remote ? 0 : 2 * frame.dlc;
  const int length = 1 + id_digits + 1 + data_digits + 1;
  if (capacity < length) return 0;
  constexpr char kHex[] = "0123456789ABCDEF";
  int n = 0;
  out[n++] = frame.remote ? (frame.extended ? 'R' : 'r') : (frame.extended ? 'T' : 't');
  for (int d = id_digits - 1; d >= 0; --d) out[n++] = kHex[(frame.id >> (4 * d)) & 0xFU];
  out[n++] = static_cast<char>('0' + frame.dlc);
  for (int i = 0; i < data_digits / 2; ++i) {
    out[n++] = kHex[frame.data[i] >> 4];
    out[n++] = kHex[frame.data[i] & 0xFU];
  }
  out[n++] = '\r';
  return n;
}

class SlcanDecoder {
 public:
  // One character from the line. kOk: a frame line ended, *frame holds it (timestamp_ns left 0);
  // kUnavailable: no frame yet (mid-line, or a reply line); kMalformed: a line ended that is not
  // a valid frame (counted; the next line starts afresh).
  Status Feed(char c, CanFrame* frame) {
    if (c == '\a') {
      ++error_replies_;
      length_ = 0;
      overlong_ = false;
      return Status::kUnavailable;
    }
    if (c != '\r') {
      if (length_ < kSlcanMaxLine - 1) {
        line_[length_++] = c;
      } else {
        overlong_ = true;  // kept until its \r, then refused
      }
      return Status::kUnavailable;
    }
    const int length = length_;
    const bool overlong = overlong_;
    length_ = 0;
    overlong_ = false;
    if (length == 0) {
      return Status::kUnavailable;  // a command's OK
    }
    if (overlong || !Parse(length, frame)) {
      ++malformed_;
      return Status::kMalformed;
    }
    return Status::kOk;
  }

  std::uint32_t malformed() const { return malformed_; }
  std::uint32_t error_replies() const { return error_replies_; }

 private:
  static int HexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  }

  // Digits line_[from, from + count) as a number; false on a non-hex digit.
  bool Hex(int from, int count, std::uint32_t* value) const {
    std::uint32_t v = 0;
    for (int i = from; i < from + count; ++i) {
      const int digit = HexValue(line_[i]);
      if (digit < 0) return false;
      v = (v << 4) | static_cast<std::uint32_t>(digit);
    }
    *value = v;
    return true;
  }

  bool Parse(int length, CanFrame* frame) const {
    const char kind = line_[0];
    if (kind != 't' && kind != 'T' && kind != 'r' && kind != 'R') return false;
    CanFrame f;
    f.extended = kind == 'T' || kind == 'R';
    f.remote = kind == 'r' || kind == 'R';
    const int id_digits = f.extended ? 8 : 3;
    if (length < 1 + id_digits + 1) return false;
    std::uint32_t id = 0;
    if (!Hex(1, id_digits, &id) || id > (f.extended ? kExtendedIdMask : kStandardIdMask)) {
      return false;
    }
    f.id = id;
    const char dlc = line_[1 + id_digits];
    if (dlc < '0' || dlc > '8') return false;
    f.dlc = static_cast<std::uint8_t>(dlc - '0');
    const int data_digits = f.remote ? 0 : 2 * f.dlc;
    const int rest = length - (1 + id_digits + 1 + data_digits);
    if (rest != 0 && rest != 4) return false;  // nothing, or the 4-digit timestamp
    for (int i = 0; i < data_digits / 2; ++i) {
      std::uint32_t byte = 0;
      if (!Hex(2 + id_digits + 2 * i, 2, &byte)) return false;
      f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(byte);
    }
    std::uint32_t timestamp_ms = 0;
    if (rest == 4 && !Hex(length - 4, 4, &timestamp_ms)) return false;
    *frame = f;
    return true;
  }

  std::array<char, kSlcanMaxLine> line_{};
  int length_ = 0;
  bool overlong_ = false;
  std::uint32_t malformed_ = 0;
  std::uint32_t error_replies_ = 0;
};

}  // namespace exo::hal
