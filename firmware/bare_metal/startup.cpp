// Start-up for the Cortex-M4F example on mps2-an386 (qemu): the vector table, the reset handler
// (copy .data, zero .bss, enable the FPU, run the static constructors, call app_main), and the few C++
// runtime hooks a bare-metal program without a heap needs.
#include <cstddef>
#include <cstdint>

extern "C" {
extern std::uint32_t __data_load__, __data_start__, __data_end__, __bss_start__, __bss_end__, __stack_top__;
extern void (*__init_array_start)(void);
extern void (*__init_array_end)(void);
int app_main();  // the program (main() may not be called from C++)
void Reset_Handler();
void Fault_Handler();

// Static destructors never run on bare metal (app_main does not return): registering them is a no-op,
// and it needs no memory.
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }
void* __dso_handle = nullptr;
}

// The HAL interfaces have virtual destructors, whose "deleting" variants name operator delete.
// Nothing is ever deleted here (there is no heap: malloc would not link, _sbrk is not provided),
// so a call is a bug: it traps.
void operator delete(void*) noexcept { __builtin_trap(); }
void operator delete(void*, std::size_t) noexcept { __builtin_trap(); }

extern "C" void Fault_Handler() {
  for (;;) __builtin_trap();
}

extern "C" void Reset_Handler() {
  for (std::uint32_t *s = &__data_load__, *d = &__data_start__; d < &__data_end__;) *d++ = *s++;
  for (std::uint32_t* d = &__bss_start__; d < &__bss_end__;) *d++ = 0;
#if defined(__ARM_FP)
  // CPACR: full access to CP10 and CP11 (the FPU) before any floating-point instruction.
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88) |= (0xFu << 20);
  __asm__ volatile("dsb\n isb" ::: "memory");
#endif
  for (void (**f)(void) = &__init_array_start; f < &__init_array_end; ++f) (*f)();
  app_main();
  for (;;) {
  }
}

// Initial stack pointer, reset, then NMI, HardFault, MemManage, BusFault, UsageFault.
__attribute__((section(".vectors"), used)) void (*const g_vectors[])(void) = {
    reinterpret_cast<void (*)(void)>(&__stack_top__), Reset_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler,                                    Fault_Handler, Fault_Handler,
};
