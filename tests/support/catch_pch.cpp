// SPDX-License-Identifier: MIT
// The translation unit that owns the unit tests' precompiled Catch2 header (tests/CMakeLists.txt):
// CMake builds the header's PCH with this file's flags, and the tests reuse it.
