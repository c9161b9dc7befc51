// SPDX-License-Identifier: MIT
// The host side of the board smoke test: the same kernel and closed forms as the target image.
#include <catch2/catch.hpp>
#include <cstdlib>

#include "alloc_counter.hpp"
#include "smoke_kernel.hpp"

TEST_CASE("5x5 fixed-size solve recovers the constructed solution", "[unit][smoke]") {
  CHECK(exo::test::SmokeSolveError<double>() < 1e-14);
  CHECK(exo::test::SmokeSolveError<float>() < 2e-6F);
}

TEST_CASE("first-order recursion follows 1 - p^n", "[unit][smoke]") {
  CHECK(exo::test::SmokeFilterError<double>(0.99, 1000) < 1e-13);
  CHECK(exo::test::SmokeFilterError<float>(0.99F, 1000) < 1e-5F);
}

TEST_CASE("fixed-size kernels do not allocate", "[unit][smoke]") {
  exo::test::AllocationScope scope;
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    sum += exo::test::SmokeSolveError<double>();
  }
  CHECK(scope.Allocations() == 0);
  CHECK(sum < 1e-10);
}

TEST_CASE("the allocation counter sees heap use", "[unit][smoke]") {
  exo::test::AllocationScope scope;
  // volatile pointers: the optimiser may not elide an allocation whose address escapes.
  int* volatile block = new int[16];
  delete[] block;
  void* volatile raw = std::malloc(32);
  std::free(raw);
  CHECK(scope.Allocations() == 2);
}
