// Between the calibration store (cal_store.h: pages, sequence, CRC) and the
// firmware's configuration: which parameters a save takes (cal.* and the
// four out.cal_*), the checks a record must pass before boot runs on it, and
// what `status` reports about it (cal=flash cal_seq=N, or cal=defaults).
// Portable, no heap; the flash is reached only through FlashPages.
#ifndef MEESO_CORE_CAL_PERSIST_H
#define MEESO_CORE_CAL_PERSIST_H

#include <stdint.h>

#include "cal_store.h"
#include "config.h"

namespace meeso {

enum class CalSource : uint8_t {
  kDefaults = 0,  // no valid record at boot, and nothing saved since
  kFlash = 1,     // record `seq` was loaded at boot or written by the last save
};

struct CalState {
  CalSource source;
  uint32_t seq;  // 0 with kDefaults
};

enum class CalSaveResult : uint8_t {
  kOk = 0,
  kNoFlash = 1,     // the board has no calibration pages
  kFlashError = 2,  // the controller reported an error or the read-back differs
};

// The stored subset of a config.
StoredCal stored_from_config(const Config& cfg);
// Puts a record's values into *cfg when each is inside its parameter's range
// (the contract's table) and the result passes config_check; else false and
// *cfg unchanged (a record written by another firmware version, say).
bool apply_stored(const StoredCal& c, Config* cfg);
// Boot: the newest valid record into *cfg, or *cfg left at what it holds (the
// defaults) when there is none or no flash.
CalState cal_boot(FlashPages* flash, Config* cfg);
// Writes cfg's calibration as a new record and reads it back. *state becomes
// kFlash with the new sequence number on success, and is untouched otherwise.
// Blocks for one page erase-and-write: call from service(), never the tick.
CalSaveResult cal_save(FlashPages* flash, const Config& cfg, CalState* state);

}  // namespace meeso

#endif  // MEESO_CORE_CAL_PERSIST_H
