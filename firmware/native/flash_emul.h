// Emulated flash for the calibration store: FlashPages over two RAM pages
// with the SAM3X's page semantics (erase sets every byte to 0xFF, then the
// page is programmed word by word), and a power cut that can strike at any
// step of an erase-and-write: during the erase the page is left with
// undefined contents; during programming, the words before the cut are
// written, the word being programmed is undefined, the rest still erased.
#ifndef MEESO_NATIVE_FLASH_EMUL_H
#define MEESO_NATIVE_FLASH_EMUL_H

#include <stdint.h>

#include "cal_store.h"

namespace meeso {

class EmulFlash : public FlashPages {
 public:
  static const uint32_t kWordsPerPage = kPageBytes / 4;
  // Steps of one erase_write: the erase, then one per programmed word.
  static const uint32_t kStepsPerWrite = 1 + kWordsPerPage;

  EmulFlash();
  bool erase_write(uint8_t slot, const uint8_t* page) override;
  void read(uint8_t slot, uint8_t* page) override;

  // The power fails when `steps` more steps have run (0 = before the next
  // step starts); -1 = never. After a cut every operation fails until power_on().
  void cut_power_after(int32_t steps) { cut_in_ = steps; }
  void power_on() { dead_ = false; cut_in_ = -1; }
  bool dead() const { return dead_; }
  uint32_t steps() const { return steps_; }  // steps run since construction
  void blank();                              // every byte 0xFF (a chip erase)
  uint8_t* raw(uint8_t slot) { return mem_[slot]; }

 private:
  bool step();  // false when the power fails now
  uint8_t garbage();
  uint8_t mem_[kSlots][kPageBytes];
  int32_t cut_in_;
  bool dead_;
  uint32_t steps_;
  uint32_t noise_;
};

}  // namespace meeso

#endif  // MEESO_NATIVE_FLASH_EMUL_H
