// SPDX-License-Identifier: MIT
// Counts heap allocations on the host: global operator new/new[] (every overload) are replaced,
// and test executables link with --wrap for malloc, calloc and realloc. A kernel test wraps its
// steps in an AllocationScope and asserts that nothing was allocated.
#pragma once

#include <cstdint>

namespace exo::test {

// Allocations (operator new and malloc family) since the process started.
std::uint64_t AllocationsSoFar();

class AllocationScope {
 public:
  AllocationScope() : start_(AllocationsSoFar()) {}
  std::uint64_t Allocations() const { return AllocationsSoFar() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace exo::test
