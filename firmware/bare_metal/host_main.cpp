// The bare-metal example built for the host with Scalar = double: the reference the Cortex-M4F
// image's output is compared with (tests/cross/compare_example.py).
#include <cstdio>

#include "example_loop.hpp"

static rths::bare_metal::ExampleStorage<double> g_single_rate, g_multi_rate;

int main() {
  using namespace rths::bare_metal;
  const auto emit = [](const char* line) { std::printf("%s\n", line); };
  const int single = run_example<double>(g_single_rate, emit, kSingleRate);
  const int multi = run_example<double>(g_multi_rate, emit, kMultiRate);
  return single != 0 ? single : multi;
}
