// The Cortex-M3 DWT cycle counter, by raw address: the Arduino SAM core's
// bundled CMSIS core_cm3.h has no DWT struct (docs/reference/due.md §6). It is the one
// time base that is exact, cheap to read and usable inside the tick ISR.
#ifndef MEESO_DUE_DWT_H
#define MEESO_DUE_DWT_H

#include <stdint.h>

namespace meeso {
namespace due {

static const uint32_t kCpuHz = 84000000u;       // MCK (VARIANT_MCK)
static const uint32_t kCyclesPerUs = kCpuHz / 1000000u;

inline volatile uint32_t& dwt_reg(uint32_t addr) { return *reinterpret_cast<volatile uint32_t*>(addr); }

// DEMCR.TRCENA powers the DWT block; DWT_CTRL.CYCCNTENA starts the counter.
inline void dwt_start() {
  dwt_reg(0xE000EDFCu) |= (1u << 24);
  dwt_reg(0xE0001004u) = 0;
  dwt_reg(0xE0001000u) |= 1u;
}

// Wraps every 2^32 / 84 MHz = 51.1 s; callers use differences only.
inline uint32_t dwt_cycles() { return dwt_reg(0xE0001004u); }

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_DWT_H
