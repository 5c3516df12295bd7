// The TABLE law's tables: V = table(theta + phase), P points over one magnet
// turn (point i at i/P of a turn), linear between points, wrapping from the
// last point back to the first (docs/protocol.md, "table").
//
// Two buffers. The tick reads the running one; service() uploads into the
// other (begin / put / commit) and a commit only raises a flag that the tick
// acts on at its start by switching buffers. So the tick never sees a
// half-written table, and a bad or incomplete upload leaves the running table
// as it was. While a switch waits for the tick, service() refuses to touch
// the buffers (E_BUSY), exactly like a pending configuration change.
//
// Values are whole millivolts within +-3000 (the IPMC's hard 3 V limit), so
// the tick interpolates in integers: one 32x32->64 multiply splits the angle
// into a point index and a 16-bit fraction, then one int->float conversion
// and one multiply give volts (a few dozen instructions on the M3).
//
// The CRC (CRC-16/CCITT-FALSE, as the protocol lines) runs over the point
// count as one byte and then each point as int16 little-endian; `status`,
// `id` and `table get` report it, so a host can tell which table runs.
#ifndef MEESO_CORE_TABLE_STORE_H
#define MEESO_CORE_TABLE_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "contract_gen.h"  // kTableMaxPoints, kTableLimitMv

namespace meeso {

struct Table {
  uint8_t points;                  // 1..kTableMaxPoints
  int16_t mv[kTableMaxPoints];     // points used: [0, points)
  uint16_t crc;                    // table_crc() of the above
};

uint16_t table_crc(const Table& t);

// What an upload step did. kOk changes state; every other result changes nothing.
enum class TableResult : uint8_t {
  kOk = 0,
  kBusy,          // a switch is still waiting for the tick
  kPoints,        // begin: points not in [1, kTableMaxPoints]
  kNotOpen,       // put/commit without a begin
  kIndex,         // put: index + count beyond the upload's points
  kValue,         // put: a value beyond +-kTableLimitMv (bad_index says which)
  kIncomplete,    // commit: not every point was written
  kCrcMismatch,   // commit: the host's CRC is not the staged table's
};

class TableStore {
 public:
  TableStore() { reset(); }
  // Both buffers: one point at 0 mV (the TABLE law is 0 V until a table is uploaded).
  void reset();

  // --- service() side -------------------------------------------------------
  TableResult begin(uint32_t points);
  // values[0..n) into points [index, index + n); all checked before any is written.
  TableResult put(uint32_t index, const int32_t* values, uint32_t n, uint32_t* bad_index);
  // The staged table becomes the running one at the next tick if complete and
  // its CRC equals `host_crc`; *staged_crc gets the staged table's CRC.
  TableResult commit(uint16_t host_crc, uint16_t* staged_crc);
  bool switch_pending() const { return swap_; }
  bool upload_open() const { return open_; }
  uint32_t points_written() const;
  uint32_t upload_points() const { return open_ ? tables_[staging_()].points : 0; }
  // The table that runs from the next tick on (the committed one).
  const Table& accepted() const { return tables_[accepted_]; }

  // --- tick side ------------------------------------------------------------
  // At the start of the tick: a committed table starts running.
  void adopt() {
    if (swap_) {
      run_ = static_cast<uint8_t>(run_ ^ 1u);
      __atomic_signal_fence(__ATOMIC_SEQ_CST);
      swap_ = false;
    }
  }
  // Volts at x = theta + phase as a binary angle (2^32 = one turn).
  float volts_at(uint32_t x_bam) const;
  const Table& running() const { return tables_[run_]; }

 private:
  uint8_t staging_() const { return static_cast<uint8_t>(accepted_ ^ 1u); }

  Table tables_[2];
  uint8_t run_;        // the tick's buffer (written by the tick only)
  uint8_t accepted_;   // service's: the committed buffer (== run_ unless swap_)
  volatile bool swap_;
  bool open_;          // an upload was begun into the staging buffer
  uint64_t written_;   // staging points written, one bit each
};

}  // namespace meeso

#endif  // MEESO_CORE_TABLE_STORE_H
