// Deterministic instruction counting on the emulated Cortex-M3.
//
// QEMU's -icount shift=N advances virtual time by exactly 2^N ns per executed
// instruction, and SysTick counts virtual time at a fixed clock, so a SysTick
// delta is proportional to the instructions executed in between (no cache,
// wait-state or host-load effects). The counts-per-instruction factor is not
// assumed: calibrate() runs a hand-written loop of a known instruction count
// twice with different lengths and takes the slope, which also cancels the
// fixed cost of the measurement itself. On native builds every reading is 0.
#ifndef MEESO_TARGET_INSTR_COUNTER_H
#define MEESO_TARGET_INSTR_COUNTER_H

#include <stdint.h>

namespace instr {

// Starts the counter (SysTick free-running, 24-bit, processor clock).
void start();
// A raw, monotonically increasing reading in counter units (the 24-bit
// SysTick down-counter unwrapped; callers keep windows far below 2^24 units).
uint32_t now();
// Measures the factor; returns false if the counter does not move
// (not running under QEMU -icount, or native).
bool calibrate();
// Counter units per instruction, times 1000 (integer so that the report does
// not depend on float formatting).
uint32_t units_per_kinstr();
// Converts a delta in counter units to instructions, rounded to nearest.
uint32_t to_instructions(uint32_t units);
// Instructions a bracket now()...now() costs by itself (subtracted by users).
uint32_t bracket_instructions();

}  // namespace instr

#endif  // MEESO_TARGET_INSTR_COUNTER_H
