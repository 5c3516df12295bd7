// Reset and fault entry points, the vector table and the C++ runtime stubs for
// the bare-metal Cortex-M3 images (QEMU mps2-an385). Written for this project:
// the core needs only .data copied, .bss zeroed and static constructors run.
#include <stdint.h>

#include "semihost.h"

extern "C" {
extern uint32_t __data_load;
extern uint32_t __data_start;
extern uint32_t __data_end;
extern uint32_t __bss_start;
extern uint32_t __bss_end;
extern uint32_t __stack_top;
typedef void (*InitFn)();
extern InitFn __init_array_start[];
extern InitFn __init_array_end[];

void Reset_Handler();
void Fault_Handler();
void Default_Handler();

// Objects with static storage register destructors that never run (the image
// ends through a semihosting exit); these satisfy the compiler's references.
void* __dso_handle = 0;
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
void __cxa_pure_virtual() { Fault_Handler(); }
}

namespace {

void report_and_exit(const char* what, int status) {
  const int32_t out = semihost::open_write(":tt");
  if (out >= 0) {
    uint32_t n = 0;
    while (what[n] != '\0') ++n;
    semihost::write(out, what, n);
  }
  semihost::exit(status);
}

}  // namespace

extern "C" void Reset_Handler() {
  // The Cortex-M3 traps unaligned or divide-by-zero only when asked; ask, so a
  // bug the Due would also trip on shows up here as a fault, not as garbage.
  volatile uint32_t* const ccr = reinterpret_cast<volatile uint32_t*>(0xE000ED14u);
  *ccr |= (1u << 4);  // DIV_0_TRP
  const uint32_t* src = &__data_load;
  for (uint32_t* dst = &__data_start; dst < &__data_end; ++dst, ++src) *dst = *src;
  for (uint32_t* dst = &__bss_start; dst < &__bss_end; ++dst) *dst = 0;
  for (InitFn* fn = __init_array_start; fn < __init_array_end; ++fn) (*fn)();
  // ISO C++ forbids calling main() from C++; a crt0 calls it from assembly,
  // and so does this (main's symbol is never mangled). AAPCS: result in r0.
  register int rc __asm__("r0");
  __asm__ volatile("bl main" : "=r"(rc) : : "r1", "r2", "r3", "r12", "lr", "memory", "cc");
  semihost::exit(rc);
}

extern "C" void Fault_Handler() { report_and_exit("FAULT: hard/bus/usage fault on the target\n", 3); }

extern "C" void Default_Handler() { report_and_exit("FAULT: unexpected interrupt on the target\n", 4); }

// Cortex-M3 system exceptions only; the runner enables no device interrupt.
typedef void (*Vector)();
extern "C" const Vector g_vectors[16] __attribute__((section(".vectors"), used)) = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    Default_Handler,  // NMI
    Fault_Handler,    // HardFault
    Fault_Handler,    // MemManage
    Fault_Handler,    // BusFault
    Fault_Handler,    // UsageFault
    0,
    0,
    0,
    0,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMon
    0,
    Default_Handler,  // PendSV
    Default_Handler,  // SysTick (polled, never enabled as an interrupt)
};
