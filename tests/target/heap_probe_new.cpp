// SPDX-License-Identifier: MIT
// Must fail to link: the image asks for heap memory through operator new.
int main() {
  int* volatile value = new int(42);
  const int result = *value - 42;
  delete value;
  return result;
}
