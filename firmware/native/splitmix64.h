// splitmix64: the emulators' pseudo-random source. Tiny, well mixed and
// integer-only, so each emulator's noise follows from its seed alone and a run
// is reproducible on every host (no <random>, whose distributions differ
// between standard libraries).
#ifndef MEESO_NATIVE_SPLITMIX64_H
#define MEESO_NATIVE_SPLITMIX64_H

#include <stdint.h>

namespace meeso {

// Advances *state and returns the next 64 random bits.
inline uint64_t splitmix64_next(uint64_t* state) {
  *state += 0x9E3779B97F4A7C15ull;
  uint64_t z = *state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace meeso

#endif  // MEESO_NATIVE_SPLITMIX64_H
