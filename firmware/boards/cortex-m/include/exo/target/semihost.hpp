// SPDX-License-Identifier: MIT
// Console and exit status of a target image under QEMU, over Arm semihosting.
// No stdio, no heap: strings go out whole through SYS_WRITE0, numbers are formatted here.
#pragma once

#include <cstdint>

namespace exo::target {

// Writes a NUL-terminated string to the debugger console.
void Print(const char* text);
void PrintInt(std::int64_t value);
// Prints value in scientific notation with `significant` digits (1..17), e.g. 1.2345e-03.
void PrintDouble(double value, int significant = 10);
// Prints value in fixed notation with `decimals` digits after the point (|value| < 9.2e18).
void PrintFixed(double value, int decimals = 1);
// The image's command line (QEMU: -semihosting-config ...,arg=A,arg=B gives "A B"), NUL-terminated
// in buffer[0, capacity): its length, or -1 if the host gave none or it does not fit.
int CommandLine(char* buffer, int capacity);
// Ends the run; QEMU exits with `status` (0 = success).
[[noreturn]] void Exit(int status);

}  // namespace exo::target
