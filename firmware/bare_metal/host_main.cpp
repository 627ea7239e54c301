// The bare-metal example built for the host with Scalar = double: the reference the Cortex-M4F
// image's output is compared with (tests/cross/compare_example.py).
#include <cstdio>

#include "example_loop.hpp"

static rths::bare_metal::ExampleStorage<double> g_storage;

int main() {
  return rths::bare_metal::run_example<double>(g_storage, [](const char* line) { std::printf("%s\n", line); });
}
