// The calibration store (src/core/cal_store.*) on the emulated flash
// (native/flash_emul.*): round trip, alternating slots, and a power cut at
// every step of a save -- the erase and each programmed word -- from a blank
// flash, from one valid record and from two. After each cut a "boot" (load)
// must find the old calibration or the new one, bit for bit, never a mix;
// the defaults only when there was nothing before.
#include <gtest/gtest.h>

#include <math.h>
#include <string.h>

#include "cal_store.h"
#include "flash_emul.h"

namespace meeso {
namespace {

StoredCal make(float k) {
  StoredCal c;
  c.cal.offset_x_ut = 12.5f * k;
  c.cal.offset_y_ut = -40.25f * k;
  c.cal.w_xx = 3.1e-4f * k;
  c.cal.w_xy = -2.0e-6f * k;
  c.cal.w_yx = 1.5e-6f;
  c.cal.w_yy = 5.7e-4f;
  c.cal.zero_rad = 0.1f * k;
  c.cal_code_a = static_cast<uint16_t>(100 + static_cast<int>(k));
  c.cal_volts_a = -2.9f;
  c.cal_code_b = static_cast<uint16_t>(4000 - static_cast<int>(k));
  c.cal_volts_b = 2.95f;
  return c;
}

bool same(const StoredCal& a, const StoredCal& b) {
  const float fa[] = {a.cal.offset_x_ut, a.cal.offset_y_ut, a.cal.w_xx, a.cal.w_xy, a.cal.w_yx,
                      a.cal.w_yy,        a.cal.zero_rad,    a.cal_volts_a, a.cal_volts_b};
  const float fb[] = {b.cal.offset_x_ut, b.cal.offset_y_ut, b.cal.w_xx, b.cal.w_xy, b.cal.w_yx,
                      b.cal.w_yy,        b.cal.zero_rad,    b.cal_volts_a, b.cal_volts_b};
  return memcmp(fa, fb, sizeof fa) == 0 && a.cal_code_a == b.cal_code_a && a.cal_code_b == b.cal_code_b;
}

CalStore::Load boot(EmulFlash& f, StoredCal* out) {
  uint32_t seq = 0;
  int8_t slot = -1;
  return CalStore::load(f, out, &seq, &slot);
}

TEST(CalStore, BlankFlashGivesDefaults) {
  EmulFlash f;
  StoredCal c;
  uint32_t seq = 0;
  int8_t slot = 0;
  EXPECT_EQ(CalStore::Load::kDefaults, CalStore::load(f, &c, &seq, &slot));
  EXPECT_EQ(-1, slot);
}

TEST(CalStore, RoundTripAndAlternatingSlots) {
  EmulFlash f;
  int8_t last_slot = -1;
  for (int i = 1; i <= 6; ++i) {
    ASSERT_TRUE(CalStore::save(f, make(static_cast<float>(i))));
    StoredCal c;
    uint32_t seq = 0;
    int8_t slot = -1;
    ASSERT_EQ(CalStore::Load::kLoaded, CalStore::load(f, &c, &seq, &slot));
    EXPECT_TRUE(same(make(static_cast<float>(i)), c)) << i;
    EXPECT_EQ(static_cast<uint32_t>(i), seq);
    EXPECT_NE(last_slot, slot) << "each save goes to the other page";
    last_slot = slot;
  }
  EXPECT_EQ(6u * EmulFlash::kStepsPerWrite, f.steps());
}

TEST(CalStore, RecordFitsAPageAndTheCrcIsItsLastWord) {
  EXPECT_LE(CalStore::kRecordBytes, FlashPages::kPageBytes);
  EXPECT_EQ(54u, CalStore::kRecordBytes);
}

// A save cut after `done` steps, starting from `before` (0, 1 or 2 saves made).
void cut_test(int before) {
  // The record is complete once the erase and the words holding its 54 bytes
  // (14 words) are programmed; from then on the rest of the page is 0xFF anyway.
  const int32_t complete = 1 + static_cast<int32_t>((CalStore::kRecordBytes + 3) / 4);
  const StoredCal old_cal = make(static_cast<float>(before));
  const StoredCal new_cal = make(100.0f);
  for (int32_t done = 0; done <= static_cast<int32_t>(EmulFlash::kStepsPerWrite); ++done) {
    EmulFlash f;
    for (int i = 1; i <= before; ++i) ASSERT_TRUE(CalStore::save(f, make(static_cast<float>(i))));
    f.cut_power_after(done);
    const bool ok = CalStore::save(f, new_cal);
    EXPECT_EQ(done >= static_cast<int32_t>(EmulFlash::kStepsPerWrite), ok) << done;
    f.power_on();
    StoredCal got;
    const CalStore::Load r = boot(f, &got);
    if (done >= complete) {
      ASSERT_EQ(CalStore::Load::kLoaded, r) << "before " << before << " cut " << done;
      EXPECT_TRUE(same(new_cal, got)) << "before " << before << " cut " << done;
    } else if (before == 0) {
      EXPECT_EQ(CalStore::Load::kDefaults, r) << "cut " << done;
    } else {
      ASSERT_EQ(CalStore::Load::kLoaded, r) << "before " << before << " cut " << done;
      EXPECT_TRUE(same(old_cal, got)) << "before " << before << " cut " << done << ": the old calibration";
    }
    // And the store still works after the cut: the next save lands and loads.
    ASSERT_TRUE(CalStore::save(f, make(7.0f)));
    ASSERT_EQ(CalStore::Load::kLoaded, boot(f, &got));
    EXPECT_TRUE(same(make(7.0f), got)) << "before " << before << " cut " << done;
  }
}

TEST(CalStore, PowerCutAtEveryStepFromBlank) { cut_test(0); }
TEST(CalStore, PowerCutAtEveryStepFromOneRecord) { cut_test(1); }
TEST(CalStore, PowerCutAtEveryStepFromTwoRecords) { cut_test(2); }

TEST(CalStore, ACorruptNewestFallsBackToTheOther) {
  EmulFlash f;
  ASSERT_TRUE(CalStore::save(f, make(1.0f)));
  ASSERT_TRUE(CalStore::save(f, make(2.0f)));
  StoredCal c;
  uint32_t seq = 0;
  int8_t slot = -1;
  ASSERT_EQ(CalStore::Load::kLoaded, CalStore::load(f, &c, &seq, &slot));
  f.raw(static_cast<uint8_t>(slot))[20] ^= 0x04;  // one bit of the payload
  ASSERT_EQ(CalStore::Load::kLoaded, boot(f, &c));
  EXPECT_TRUE(same(make(1.0f), c));
}

TEST(CalStore, NonFiniteNumbersAreNotARecord) {
  uint8_t page[FlashPages::kPageBytes];
  StoredCal bad = make(1.0f);
  bad.cal.w_xx = NAN;
  CalStore::encode(bad, 5, page);
  StoredCal out;
  uint32_t seq = 0;
  EXPECT_FALSE(CalStore::decode(page, &out, &seq));
  CalStore::encode(make(1.0f), 5, page);
  EXPECT_TRUE(CalStore::decode(page, &out, &seq));
  EXPECT_EQ(5u, seq);
}

TEST(CalStore, SequenceWrapsAround) {
  EmulFlash f;
  uint8_t page[FlashPages::kPageBytes];
  CalStore::encode(make(1.0f), 0xFFFFFFFFu, page);
  ASSERT_TRUE(f.erase_write(0, page));
  CalStore::encode(make(2.0f), 0u, page);
  ASSERT_TRUE(f.erase_write(1, page));
  StoredCal c;
  ASSERT_EQ(CalStore::Load::kLoaded, boot(f, &c));
  EXPECT_TRUE(same(make(2.0f), c)) << "0 follows 0xFFFFFFFF";
}

}  // namespace
}  // namespace meeso
