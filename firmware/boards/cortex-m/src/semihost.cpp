// SPDX-License-Identifier: MIT
#include "exo/target/semihost.hpp"

#include <cmath>
#include <cstdint>

namespace exo::target {
namespace {

constexpr int kSysWrite0 = 0x04;
constexpr int kSysGetCmdline = 0x15;
constexpr int kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

int SemihostCall(int operation, const void* argument) {
  register int r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// Writes the decimal digits of `value` into the end of `buffer`; returns the first digit.
char* FormatUnsigned(std::uint64_t value, char* end) {
  *--end = '\0';
  do {
    *--end = static_cast<char>('0' + value % 10U);
    value /= 10U;
  } while (value != 0U);
  return end;
}

}  // namespace

int CommandLine(char* buffer, int capacity) {
  if (capacity < 1) return -1;
  struct {
    char* buffer;
    int length;
  } block{buffer, capacity};
  if (SemihostCall(kSysGetCmdline, &block) != 0) {
    buffer[0] = '\0';
    return -1;
  }
  return block.length;
}

void Print(const char* text) {
  SemihostCall(kSysWrite0, text);
}

void PrintInt(std::int64_t value) {
  char buffer[24];
  const bool negative = value < 0;
  const std::uint64_t magnitude =
      negative ? static_cast<std::uint64_t>(-(value + 1)) + 1U : static_cast<std::uint64_t>(value);
  char* first = FormatUnsigned(magnitude, buffer + sizeof buffer);
  if (negative) {
    *--first = '-';
  }
  Print(first);
}

void PrintDouble(double value, int significant) {
  if (std::isnan(value)) {
    Print("nan");
    return;
  }
  if (std::isinf(value)) {
    Print(value > 0 ? "inf" : "-inf");
    return;
  }
  significant = significant < 1 ? 1 : (significant > 17 ? 17 : significant);
  if (value < 0) {
    Print("-");
    value = -value;
  }
  int exponent = value == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(value)));
  std::uint64_t scale = 1;
  for (int i = 1; i < significant; ++i) {
    scale *= 10U;
  }
  const double mantissa = value / std::pow(10.0, exponent);
  // Rounded by hand: newlib's llround() loses precision above 2^24 on the hard-float multilibs.
  auto digits = static_cast<std::uint64_t>(mantissa * static_cast<double>(scale) + 0.5);
  if (digits >= scale * 10U) {  // rounding carried into a new leading digit
    digits /= 10U;
    ++exponent;
  }
  char buffer[24];
  char* text = FormatUnsigned(digits, buffer + sizeof buffer);
  char out[32];
  int n = 0;
  out[n++] = text[0];
  if (text[1] != '\0') {
    out[n++] = '.';
    for (const char* c = text + 1; *c != '\0'; ++c) {
      out[n++] = *c;
    }
  }
  out[n++] = 'e';
  out[n++] = exponent < 0 ? '-' : '+';
  const int magnitude = exponent < 0 ? -exponent : exponent;
  if (magnitude >= 100) {
    out[n++] = static_cast<char>('0' + (magnitude / 100) % 10);
  }
  out[n++] = static_cast<char>('0' + (magnitude / 10) % 10);
  out[n++] = static_cast<char>('0' + magnitude % 10);
  out[n] = '\0';
  Print(out);
}

void PrintFixed(double value, int decimals) {
  if (std::isnan(value) || std::isinf(value) || std::fabs(value) >= 9.2e18) {
    PrintDouble(value);
    return;
  }
  decimals = decimals < 0 ? 0 : (decimals > 9 ? 9 : decimals);
  std::uint64_t scale = 1;
  for (int i = 0; i < decimals; ++i) {
    scale *= 10U;
  }
  if (value < 0) {
    Print("-");
    value = -value;
  }
  const auto scaled = static_cast<std::uint64_t>(value * static_cast<double>(scale) + 0.5);
  char buffer[24];
  Print(FormatUnsigned(scaled / scale, buffer + sizeof buffer));
  if (decimals > 0) {
    char fraction[16];
    std::uint64_t rest = scaled % scale;
    fraction[decimals] = '\0';
    for (int i = decimals - 1; i >= 0; --i) {
      fraction[i] = static_cast<char>('0' + rest % 10U);
      rest /= 10U;
    }
    Print(".");
    Print(fraction);
  }
}

void Exit(int status) {
  // SYS_EXIT_EXTENDED carries the status code on 32-bit Arm (QEMU exits with it).
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  for (;;) {
    SemihostCall(kSysExitExtended, block);
  }
}

}  // namespace exo::target
