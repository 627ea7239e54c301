#pragma once
// CHECK that a call throws std::invalid_argument whose message names `field` (the bad input).
// Include after <CppUTest/TestHarness.h>: it uses its macros.
#include <stdexcept>
#include <string>

namespace rths::test {

template <typename F>
void check_rejects(F f, const char* field) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    CHECK_TEXT(std::string(e.what()).find(field) != std::string::npos, e.what());
    return;
  }
  FAIL(field);
}

}  // namespace rths::test
