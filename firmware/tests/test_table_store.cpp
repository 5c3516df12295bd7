// TableStore: upload (begin/put/commit), atomic switch at the tick, checks,
// CRC, and the interpolation against an independent double evaluation.
#include <gtest/gtest.h>

#include <math.h>
#include <stdint.h>

#include "table_store.h"

namespace meeso {
namespace {

const double kTurn = 4294967296.0;

// The table law written out independently: linear in the angle, wrapping.
double ref_volts(const int32_t* mv, uint32_t p, double turns) {
  double u = (turns - floor(turns)) * p;
  uint32_t i = static_cast<uint32_t>(u);
  if (i >= p) i = p - 1;
  const double f = u - i;
  return (mv[i] + (mv[(i + 1) % p] - mv[i]) * f) / 1000.0;
}

uint16_t crc_of(const int32_t* mv, uint32_t p) {
  Table t;
  t.points = static_cast<uint8_t>(p);
  for (uint32_t i = 0; i < p; ++i) t.mv[i] = static_cast<int16_t>(mv[i]);
  return table_crc(t);
}

// Uploads and commits; the tick side adopts.
void upload(TableStore& s, const int32_t* mv, uint32_t p) {
  ASSERT_EQ(s.begin(p), TableResult::kOk);
  uint32_t bad = 0;
  for (uint32_t i = 0; i < p; i += 12) {
    const uint32_t n = p - i < 12 ? p - i : 12;
    ASSERT_EQ(s.put(i, mv + i, n, &bad), TableResult::kOk);
  }
  uint16_t staged = 0;
  ASSERT_EQ(s.commit(crc_of(mv, p), &staged), TableResult::kOk);
  s.adopt();
}

TEST(TableStore, BootsAsOneZeroPoint) {
  TableStore s;
  EXPECT_EQ(s.running().points, 1);
  EXPECT_EQ(s.volts_at(0), 0.0f);
  EXPECT_EQ(s.volts_at(0x80000000u), 0.0f);
  const int32_t zero[1] = {0};
  EXPECT_EQ(s.accepted().crc, crc_of(zero, 1));
}

TEST(TableStore, CrcIsCcittOverCountAndLittleEndianPoints) {
  // Worked by hand with the protocol's CRC: bytes 02 | e8 03 | 18 fc for {1000, -1000}
  // (CRC-16/CCITT-FALSE of "123456789" is 0x29B1, the standard check value).
  Table t;
  t.points = 2;
  t.mv[0] = 1000;
  t.mv[1] = -1000;
  uint8_t bytes[5] = {2, 0xe8, 0x03, 0x18, 0xfc};
  uint16_t crc = 0xFFFF;
  for (int k = 0; k < 5; ++k) {
    crc = static_cast<uint16_t>(crc ^ (bytes[k] << 8));
    for (int b = 0; b < 8; ++b) crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021) : static_cast<uint16_t>(crc << 1);
  }
  EXPECT_EQ(table_crc(t), crc);
}

TEST(TableStore, InterpolatesAndWrapsWithinOneMillivoltOfTheReference) {
  const int32_t mv[5] = {0, 3000, -3000, 1234, -17};
  TableStore s;
  upload(s, mv, 5);
  EXPECT_NEAR(s.volts_at(0), 0.0, 1e-6);
  EXPECT_NEAR(s.volts_at(static_cast<uint32_t>(kTurn / 5)), 3.0, 1e-3);
  uint32_t x = 12345u;
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    x = x * 1664525u + 1013904223u;
    const double err = fabs(static_cast<double>(s.volts_at(x)) - ref_volts(mv, 5, x / kTurn));
    if (err > worst) worst = err;
  }
  EXPECT_LT(worst, 0.001);  // 1 mV, below a DAC code (1.47 mV)
  // the last point runs back to the first: halfway from point 4 (-17 mV) to point 0 (0 mV)
  EXPECT_NEAR(s.volts_at(static_cast<uint32_t>(kTurn * 0.9)), -0.0085, 1e-4);
}

TEST(TableStore, SixtyFourPointsAllUsed) {
  int32_t mv[64];
  for (int i = 0; i < 64; ++i) mv[i] = (i * 97) % 6001 - 3000;
  TableStore s;
  upload(s, mv, 64);
  EXPECT_EQ(s.running().points, 64);
  for (int i = 0; i < 64; ++i) {
    const uint32_t x = static_cast<uint32_t>(static_cast<uint64_t>(i) << 26);  // point i exactly
    EXPECT_NEAR(s.volts_at(x), mv[i] / 1000.0, 1e-6) << i;
  }
  EXPECT_EQ(s.accepted().crc, crc_of(mv, 64));
}

TEST(TableStore, TheTickSeesTheOldTableUntilItAdoptsTheNewOne) {
  const int32_t a[2] = {1000, 1000};
  const int32_t b[2] = {-2000, -2000};
  TableStore s;
  upload(s, a, 2);
  ASSERT_EQ(s.begin(2), TableResult::kOk);
  uint32_t bad = 0;
  ASSERT_EQ(s.put(0, b, 1, &bad), TableResult::kOk);
  EXPECT_NEAR(s.volts_at(0), 1.0, 1e-6);  // half-written upload: not seen
  ASSERT_EQ(s.put(1, b + 1, 1, &bad), TableResult::kOk);
  uint16_t staged = 0;
  ASSERT_EQ(s.commit(crc_of(b, 2), &staged), TableResult::kOk);
  EXPECT_NEAR(s.volts_at(0), 1.0, 1e-6);  // committed, not yet adopted by the tick
  EXPECT_EQ(s.accepted().crc, crc_of(b, 2));
  // while the switch waits, service() may not touch the buffers
  EXPECT_EQ(s.begin(2), TableResult::kBusy);
  EXPECT_EQ(s.put(0, b, 1, &bad), TableResult::kBusy);
  EXPECT_EQ(s.commit(0, &staged), TableResult::kBusy);
  s.adopt();
  EXPECT_NEAR(s.volts_at(0), -2.0, 1e-6);
  EXPECT_EQ(s.running().crc, crc_of(b, 2));
}

TEST(TableStore, BadOrIncompleteUploadsChangeNothing) {
  const int32_t a[3] = {500, 600, 700};
  TableStore s;
  upload(s, a, 3);
  const uint16_t crc_a = s.accepted().crc;
  uint32_t bad = 99;
  uint16_t staged = 0;
  EXPECT_EQ(s.begin(0), TableResult::kPoints);
  EXPECT_EQ(s.begin(65), TableResult::kPoints);
  EXPECT_EQ(s.put(0, a, 1, &bad), TableResult::kNotOpen);
  EXPECT_EQ(s.commit(crc_a, &staged), TableResult::kNotOpen);
  ASSERT_EQ(s.begin(3), TableResult::kOk);
  const int32_t hot[3] = {100, 3001, 200};
  EXPECT_EQ(s.put(0, hot, 3, &bad), TableResult::kValue);
  EXPECT_EQ(bad, 1u);
  EXPECT_EQ(s.points_written(), 0u);  // the good values of that put were not written either
  const int32_t cold[1] = {-3001};
  EXPECT_EQ(s.put(2, cold, 1, &bad), TableResult::kValue);
  EXPECT_EQ(s.put(2, a, 2, &bad), TableResult::kIndex);  // 2 + 2 > 3 points
  EXPECT_EQ(s.put(3, a, 1, &bad), TableResult::kIndex);
  ASSERT_EQ(s.put(0, a, 2, &bad), TableResult::kOk);
  EXPECT_EQ(s.commit(crc_a, &staged), TableResult::kIncomplete);
  ASSERT_EQ(s.put(2, a + 2, 1, &bad), TableResult::kOk);
  EXPECT_EQ(s.commit(static_cast<uint16_t>(crc_a ^ 1u), &staged), TableResult::kCrcMismatch);
  EXPECT_EQ(staged, crc_a);
  s.adopt();
  // after all that, the first table still runs and is the accepted one
  EXPECT_EQ(s.accepted().crc, crc_a);
  EXPECT_EQ(s.running().crc, crc_a);
  EXPECT_NEAR(s.volts_at(0), 0.5, 1e-6);
  // the limits themselves are accepted
  const int32_t edge[2] = {3000, -3000};
  upload(s, edge, 2);
  EXPECT_NEAR(s.volts_at(0), 3.0, 1e-6);
}

}  // namespace
}  // namespace meeso
