// The SAM3X watchdog mode word (WDT_MR, SAM3X/A datasheet, chapter
// "Watchdog Timer"). Portable, so the native tests can check it; the bit
// positions are checked against the CMSIS names in due_board.cpp.
//
// Why not the core's watchdogEnable(): it sets WDRSTEN, WDV and WDD only, so
// a debugger halting the CPU lets the watchdog run out and reset the board
// under the debugger. WDDBGHLT stops the watchdog counter while the core is
// in debug state. WDIDLEHLT stays clear: the watchdog keeps counting in idle.
#ifndef MEESO_DUE_WATCHDOG_MODE_H
#define MEESO_DUE_WATCHDOG_MODE_H

#include <stdint.h>

namespace meeso {
namespace due {

static const uint32_t kWdtMrWdvMask = 0xFFFu;       // WDV: counter reload value, bits 0-11
static const uint32_t kWdtMrWdrsten = 1u << 13;     // a timeout resets the processor
static const uint32_t kWdtMrWddShift = 16;          // WDD: delta value, bits 16-27
static const uint32_t kWdtMrWddbghlt = 1u << 28;    // halt the counter in debug state
static const uint32_t kWdtMrWdidlehlt = 1u << 29;   // halt the counter in idle (not used)
// The watchdog counts the slow clock / 128 = 256 Hz (32.768 kHz slow clock).
static const uint32_t kWdtCountsPerS = 256;

inline uint32_t wdt_counts_for_ms(uint32_t period_ms) {
  uint32_t counts = period_ms * kWdtCountsPerS / 1000u;
  if (counts == 0) counts = 1;
  if (counts > kWdtMrWdvMask) counts = kWdtMrWdvMask;
  return counts;
}

// WDD = WDV: a restart is allowed at any time (no window).
inline uint32_t wdt_mode_word(uint32_t period_ms) {
  const uint32_t counts = wdt_counts_for_ms(period_ms);
  return counts | (counts << kWdtMrWddShift) | kWdtMrWdrsten | kWdtMrWddbghlt;
}

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_WATCHDOG_MODE_H
