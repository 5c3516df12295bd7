// The calibration store's two flash pages on the Due: the last two pages of
// flash bank 1 (0x000C0000..0x000FFFFF), programmed through that bank's
// controller EFC1 while the sketch runs from bank 0 (the SAM3X8E's two banks
// can be read and programmed independently: docs/reference/due.md §9). An
// upload with bossac's -e erases the whole flash, bank 1 included, and with
// it the stored calibration (docs/calibration.md).
#ifndef MEESO_DUE_FLASH_H
#define MEESO_DUE_FLASH_H

#include <stdint.h>

#include "../core/cal_store.h"

namespace meeso {
namespace due {

class DueFlashPages : public FlashPages {
 public:
  // EEFC "erase page and write page" (EWP), then wait for FRDY (a few ms; the
  // tick keeps running meanwhile: it executes from bank 0). Call from loop()
  // only, and only while the output is OFF.
  bool erase_write(uint8_t slot, const uint8_t* page) override;
  void read(uint8_t slot, uint8_t* page) override;
};

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_FLASH_H
