// Calibration that survives power-off: the sensor calibration (cal.*) and the
// output calibration (out.cal_*) in two flash pages, each a complete record
// with a sequence number and a CRC. A save writes the slot that does not hold
// the newest valid record, so a power cut at any moment of a save leaves the
// other slot intact: a boot finds the old or the new calibration, never a mix,
// and the defaults only if neither page holds a valid record.
//
// Portable: the pages are reached through FlashPages (the Due's EFC on the
// bank the sketch does not run from, src/due/due_flash.*; an emulated bank in
// native builds). No heap; one page buffer on the caller's stack.
#ifndef MEESO_CORE_CAL_STORE_H
#define MEESO_CORE_CAL_STORE_H

#include <stdint.h>

#include "config.h"

namespace meeso {

class FlashPages {
 public:
  static const uint32_t kPageBytes = 256;  // the SAM3X8E flash page
  static const uint8_t kSlots = 2;
  // Erases the slot's page and programs it with `page` (kPageBytes); false if
  // the flash controller reported an error (or the power went).
  virtual bool erase_write(uint8_t slot, const uint8_t* page) = 0;
  virtual void read(uint8_t slot, uint8_t* page) = 0;

 protected:
  ~FlashPages() {}
};

// What is stored: the whitening/zero calibration and the two-point output
// calibration, exactly as the parameters hold them.
struct StoredCal {
  CalConfig cal;
  uint16_t cal_code_a;
  float cal_volts_a;
  uint16_t cal_code_b;
  float cal_volts_b;
};

class CalStore {
 public:
  static const uint32_t kMagic = 0x4C41434Du;  // "MCAL", little-endian
  static const uint16_t kVersion = 1;
  static const uint16_t kPayloadBytes = 7 * 4 + 2 + 4 + 2 + 4;  // 40
  // magic, version, payload length, sequence, payload, CRC-16 (CCITT) of all before it
  static const uint32_t kRecordBytes = 4 + 2 + 2 + 4 + kPayloadBytes + 2;

  enum class Load : uint8_t {
    kLoaded,    // the newest valid record
    kDefaults,  // no valid record (blank flash, an upload with erase, two bad pages)
  };

  // Serialises a record into a kPageBytes page (the unused tail stays 0xFF).
  static void encode(const StoredCal& c, uint32_t seq, uint8_t* page);
  // True for a page holding a complete, valid record (magic, version, length,
  // CRC, finite numbers).
  static bool decode(const uint8_t* page, StoredCal* out, uint32_t* seq);

  // Reads both slots and returns the newest valid record. `newest_slot` is
  // -1 with kDefaults.
  static Load load(FlashPages& flash, StoredCal* out, uint32_t* seq, int8_t* newest_slot);
  // Writes `c` with the next sequence number into the slot that does not
  // hold the newest valid record. False if the flash reported an error; the
  // previous record is then still the one load() finds.
  static bool save(FlashPages& flash, const StoredCal& c);
};

}  // namespace meeso

#endif  // MEESO_CORE_CAL_STORE_H
