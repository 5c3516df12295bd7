#include "table_store.h"

#include "crc16.h"

namespace meeso {

uint16_t table_crc(const Table& t) {
  uint16_t crc = crc16_update(kCrc16Init, t.points);
  for (uint32_t i = 0; i < t.points; ++i) {
    const uint16_t u = static_cast<uint16_t>(t.mv[i]);
    crc = crc16_update(crc, static_cast<uint8_t>(u & 0xffu));
    crc = crc16_update(crc, static_cast<uint8_t>(u >> 8));
  }
  return crc;
}

void TableStore::reset() {
  for (uint32_t b = 0; b < 2; ++b) {
    Table& t = tables_[b];
    t.points = 1;
    for (uint32_t i = 0; i < kTableMaxPoints; ++i) t.mv[i] = 0;
    t.crc = table_crc(t);
  }
  run_ = 0;
  accepted_ = 0;
  swap_ = false;
  open_ = false;
  written_ = 0;
}

TableResult TableStore::begin(uint32_t points) {
  if (swap_) return TableResult::kBusy;
  if (points < 1 || points > kTableMaxPoints) return TableResult::kPoints;
  Table& t = tables_[staging_()];
  t.points = static_cast<uint8_t>(points);
  open_ = true;
  written_ = 0;
  return TableResult::kOk;
}

TableResult TableStore::put(uint32_t index, const int32_t* values, uint32_t n,
                            uint32_t* bad_index) {
  if (swap_) return TableResult::kBusy;
  if (!open_) return TableResult::kNotOpen;
  Table& t = tables_[staging_()];
  if (n == 0 || index >= t.points || n > t.points - index) return TableResult::kIndex;
  for (uint32_t k = 0; k < n; ++k) {
    if (values[k] > kTableLimitMv || values[k] < -kTableLimitMv) {
      *bad_index = index + k;
      return TableResult::kValue;
    }
  }
  for (uint32_t k = 0; k < n; ++k) {
    t.mv[index + k] = static_cast<int16_t>(values[k]);
    written_ |= static_cast<uint64_t>(1) << (index + k);
  }
  return TableResult::kOk;
}

uint32_t TableStore::points_written() const {
  uint32_t c = 0;
  for (uint64_t w = written_; w; w &= w - 1u) ++c;
  return c;
}

TableResult TableStore::commit(uint16_t host_crc, uint16_t* staged_crc) {
  if (swap_) return TableResult::kBusy;
  if (!open_) return TableResult::kNotOpen;
  Table& t = tables_[staging_()];
  const uint64_t all = t.points == 64 ? ~static_cast<uint64_t>(0)
                                      : (static_cast<uint64_t>(1) << t.points) - 1u;
  *staged_crc = table_crc(t);
  if ((written_ & all) != all) return TableResult::kIncomplete;
  if (*staged_crc != host_crc) return TableResult::kCrcMismatch;
  t.crc = *staged_crc;
  open_ = false;
  written_ = 0;
  accepted_ = staging_();
  // Everything above is written before the flag (the tick reads the flag first).
  __atomic_signal_fence(__ATOMIC_SEQ_CST);
  swap_ = true;
  return TableResult::kOk;
}

float TableStore::volts_at(uint32_t x_bam) const {
  const Table& t = tables_[run_];
  // x * P / 2^32: the high word is the point, the low word the fraction of the way to the next.
  const uint64_t pos = static_cast<uint64_t>(x_bam) * t.points;
  const uint32_t i = static_cast<uint32_t>(pos >> 32);
  const int32_t frac = static_cast<int32_t>(static_cast<uint32_t>(pos) >> 16);  // 0..65535
  const uint32_t j = i + 1u == t.points ? 0u : i + 1u;
  const int32_t a = t.mv[i];
  const int32_t b = t.mv[j];
  // |b - a| <= 6000 and frac < 2^16: the product stays below 2^29.
  const int32_t q16_mv = a * 65536 + (b - a) * frac;
  return static_cast<float>(q16_mv) * (1.0f / 65536000.0f);
}

}  // namespace meeso
