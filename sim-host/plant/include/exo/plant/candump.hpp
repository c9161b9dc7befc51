// SPDX-License-Identifier: MIT
// One frame as a line of `candump -L`: "(seconds.micros) interface ID#DATA", the format canplayer
// replays. The plant logs what it receives in this format, over vcan, over SLCAN and in process,
// so that two runs' command frames can be compared line by line (exo-study compare).
#pragma once

#include <cstdio>

#include "exo/hal/can.hpp"

namespace exo::plant {

inline void WriteCandumpLine(std::FILE* out, const char* interface, const hal::CanFrame& f) {
  std::fprintf(out, "(%llu.%06llu) %s %03X#",
               static_cast<unsigned long long>(f.timestamp_ns / 1000000000ULL),
               static_cast<unsigned long long>((f.timestamp_ns / 1000ULL) % 1000000ULL), interface,
               f.id);
  for (int i = 0; i < f.dlc; ++i) std::fprintf(out, "%02X", f.data[i]);
  std::fputc('\n', out);
}

}  // namespace exo::plant
