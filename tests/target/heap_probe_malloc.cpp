// SPDX-License-Identifier: MIT
// Must fail to link: the image asks for heap memory through malloc.
#include <cstdlib>

int main() {
  void* volatile block = std::malloc(64);
  std::free(block);
  return 0;
}
