// The bare-metal example on a Cortex-M4F (qemu-system-arm -M mps2-an386 -semihosting): the
// controller firmware with Scalar = float, its output through semihosting.
#include <cstddef>
#include <cstdint>

#include "example_loop.hpp"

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

rths::bare_metal::ExampleStorage<float> g_storage;

}  // namespace

extern "C" int app_main() { exit_with(rths::bare_metal::run_example<float>(g_storage, write_line)); }
