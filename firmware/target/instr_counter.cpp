#include "instr_counter.h"

#if defined(__arm__)

namespace instr {
namespace {

volatile uint32_t* const kSystCsr = reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t* const kSystRvr = reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t* const kSystCvr = reinterpret_cast<volatile uint32_t*>(0xE000E018u);
const uint32_t kMask24 = 0x00FFFFFFu;

uint32_t g_last_raw = 0;
uint32_t g_total = 0;
uint32_t g_units_per_kinstr = 0;
uint32_t g_bracket = 0;

// Exactly 2*n instructions: one SUBS and one BNE per iteration.
void __attribute__((noinline)) spin(uint32_t n) {
  __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

uint32_t measure_spin(uint32_t n) {
  const uint32_t t0 = now();
  spin(n);
  return now() - t0;
}

}  // namespace

void start() {
  *kSystCsr = 0;
  *kSystRvr = kMask24;
  *kSystCvr = 0;
  *kSystCsr = (1u << 2) | 1u;  // processor clock, enabled, no interrupt
  g_last_raw = *kSystCvr & kMask24;
  g_total = 0;
}

uint32_t now() {
  const uint32_t raw = *kSystCvr & kMask24;
  // SysTick counts down; the difference modulo 2^24 is the time since the
  // previous reading, valid while readings are less than 2^24 units apart.
  g_total += (g_last_raw - raw) & kMask24;
  g_last_raw = raw;
  return g_total;
}

bool calibrate() {
  const uint32_t kShort = 1000;
  const uint32_t kLong = 21000;
  const uint32_t u_short = measure_spin(kShort);
  const uint32_t u_long = measure_spin(kLong);
  if (u_long <= u_short) return false;
  // The fixed cost (call, return, the two readings) is the same in both runs
  // and cancels in the difference of 2*(kLong - kShort) loop instructions.
  const uint64_t diff = u_long - u_short;
  g_units_per_kinstr = static_cast<uint32_t>((diff * 1000u + (kLong - kShort)) / (2u * (kLong - kShort)));
  if (g_units_per_kinstr == 0) return false;
  uint32_t best = 0xFFFFFFFFu;
  for (int i = 0; i < 8; ++i) {
    const uint32_t t0 = now();
    const uint32_t t1 = now();
    if (t1 - t0 < best) best = t1 - t0;
  }
  g_bracket = to_instructions(best);
  return true;
}

uint32_t units_per_kinstr() { return g_units_per_kinstr; }

uint32_t to_instructions(uint32_t units) {
  if (g_units_per_kinstr == 0) return 0;
  return static_cast<uint32_t>((static_cast<uint64_t>(units) * 1000u + g_units_per_kinstr / 2) /
                               g_units_per_kinstr);
}

uint32_t bracket_instructions() { return g_bracket; }

}  // namespace instr

#else  // native: nothing to count deterministically

namespace instr {
void start() {}
uint32_t now() { return 0; }
bool calibrate() { return false; }
uint32_t units_per_kinstr() { return 0; }
uint32_t to_instructions(uint32_t) { return 0; }
uint32_t bracket_instructions() { return 0; }
}  // namespace instr

#endif
