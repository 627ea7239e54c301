// The bare-metal example on a Cortex-M4 (qemu-system-arm -M mps2-an386 -semihosting): the
// controller firmware with Scalar = float on the FPU, or Q31.32 fixed point for a core without one
// (RTHS_EXAMPLE_FIXED_POINT), its output through semihosting.
#include <cstddef>
#include <cstdint>

#include "example_loop.hpp"
#include "rths/fixed/q_format_eigen.hpp"

namespace {

// ARM semihosting (BKPT 0xAB): SYS_WRITE0 prints a string, SYS_EXIT ends the program.
int semihost(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
void write_line(const char* s) {
  semihost(0x04, s);
  semihost(0x04, "\n");
}
[[noreturn]] void exit_with(int code) {
  // SYS_EXIT_EXTENDED-compatible block: ADP_Stopped_ApplicationExit and the exit code.
  const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(code)};
  semihost(0x20, block);  // SYS_EXIT_EXTENDED
  semihost(0x18, reinterpret_cast<const void*>(0x20026));  // SYS_EXIT, for hosts without the extended call
  for (;;) {
  }
}

#ifdef RTHS_EXAMPLE_FIXED_POINT
using ControllerScalar = rths::fixed::Q31_32;
#else
using ControllerScalar = float;
#endif
rths::bare_metal::ExampleStorage<ControllerScalar> g_single_rate, g_multi_rate;

}  // namespace

extern "C" int app_main() {
  using namespace rths::bare_metal;
  const int single = run_example<ControllerScalar>(g_single_rate, write_line, kSingleRate);
  const int multi = run_example<ControllerScalar>(g_multi_rate, write_line, kMultiRate);
  exit_with(single != 0 ? single : multi);
}
