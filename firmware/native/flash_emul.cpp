#include "flash_emul.h"

#include <string.h>

namespace meeso {

const uint32_t EmulFlash::kWordsPerPage;
const uint32_t EmulFlash::kStepsPerWrite;

EmulFlash::EmulFlash() : cut_in_(-1), dead_(false), steps_(0), noise_(0x12345678u) { blank(); }

void EmulFlash::blank() { memset(mem_, 0xFF, sizeof mem_); }

uint8_t EmulFlash::garbage() {
  noise_ = noise_ * 1664525u + 1013904223u;  // LCG: undefined, but reproducible
  return static_cast<uint8_t>(noise_ >> 24);
}

bool EmulFlash::step() {
  if (dead_) return false;
  if (cut_in_ == 0) {
    dead_ = true;
    return false;
  }
  if (cut_in_ > 0) --cut_in_;
  ++steps_;
  return true;
}

bool EmulFlash::erase_write(uint8_t slot, const uint8_t* page) {
  if (slot >= kSlots || dead_) return false;
  uint8_t* m = mem_[slot];
  if (!step()) {
    for (uint32_t i = 0; i < kPageBytes; ++i) m[i] = garbage();  // erase interrupted
    return false;
  }
  memset(m, 0xFF, kPageBytes);
  for (uint32_t w = 0; w < kWordsPerPage; ++w) {
    if (!step()) {
      for (uint32_t i = 0; i < 4; ++i) m[4 * w + i] = static_cast<uint8_t>(garbage() & page[4 * w + i]);
      return false;
    }
    memcpy(m + 4 * w, page + 4 * w, 4);  // programming can only clear bits of an erased word
  }
  return true;
}

void EmulFlash::read(uint8_t slot, uint8_t* page) {
  if (slot >= kSlots) return;
  memcpy(page, mem_[slot], kPageBytes);
}

}  // namespace meeso
