// Calibration that survives power-off, at the level of the whole firmware:
// the `save` command (only while OFF, exactly cal.* and out.cal_*), the boot
// that loads the newest valid record into the configuration (`status`:
// cal=flash cal_seq=N, or cal=defaults), and a power cut at every step of a
// save -- the page erase and each of its 64 word writes (native/flash_emul.*)
// -- after which a freshly booted firmware on the same flash runs on exactly
// the old calibration or exactly the new one, never a mix, and says which.
#include <gtest/gtest.h>

#include <string.h>

#include <string>

#include "cal_store.h"
#include "firmware.h"
#include "flash_emul.h"
#include "params.h"
#include "vdue_harness.h"

namespace {

using meeso::Config;
using meeso::EmulFlash;
using meeso_test::Harness;

bool starts(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

// The eleven stored values of a config, in one array (bitwise comparisons).
struct CalValues {
  float f[9];
  uint16_t code_a, code_b;
};

CalValues values_of(const Config& c) {
  CalValues v;
  const float f[9] = {c.cal.offset_x_ut, c.cal.offset_y_ut, c.cal.w_xx,         c.cal.w_xy,         c.cal.w_yx,
                      c.cal.w_yy,        c.cal.zero_rad,    c.out.cal_volts_a, c.out.cal_volts_b};
  memcpy(v.f, f, sizeof f);
  v.code_a = c.out.cal_code_a;
  v.code_b = c.out.cal_code_b;
  return v;
}

bool same(const CalValues& a, const CalValues& b) {
  return memcmp(a.f, b.f, sizeof a.f) == 0 && a.code_a == b.code_a && a.code_b == b.code_b;
}

// How many of the eleven values differ: every one must, so a mix is visible.
int differing(const CalValues& a, const CalValues& b) {
  int n = 0;
  for (int i = 0; i < 9; ++i) n += memcmp(&a.f[i], &b.f[i], sizeof(float)) != 0;
  return n + (a.code_a != b.code_a) + (a.code_b != b.code_b);
}

// The value of `key=` in a reply, "" if absent.
std::string field(const std::string& reply, const std::string& key) {
  const size_t at = reply.find(" " + key + "=");
  if (at == std::string::npos) return "";
  const size_t from = at + key.size() + 2;
  return reply.substr(from, reply.find(' ', from) - from);
}

// Two complete calibrations that differ in every value, both inside the
// parameter ranges and config_check's output-calibration rules.
const char* const kCalA[] = {"set cal.offset_x_ut 12.5", "set cal.offset_y_ut -40.25", "set cal.w_xx 0.00031",
                             "set cal.w_xy -0.000002",   "set cal.w_yx 0.0000015",    "set cal.w_yy 0.00057",
                             "set cal.zero_rad 0.1",     "outcal 100 -3.1 4000 3.05"};
const char* const kCalB[] = {"set cal.offset_x_ut -7.75", "set cal.offset_y_ut 88.5", "set cal.w_xx 0.00042",
                             "set cal.w_xy 0.000011",     "set cal.w_yx -0.000004",  "set cal.w_yy 0.00061",
                             "set cal.zero_rad -1.25",    "outcal 200 -2.9 3900 2.95"};

void apply(Harness& h, const char* const* lines) {
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(starts(h.request(lines[i]), "ok ")) << lines[i];
  h.step(2);  // the tick adopts the change
}

std::string save(Harness& h) { return h.request("save"); }

TEST(CalBoot, BlankFlashBootsOnTheDefaultsAndSaysSo) {
  Harness h;
  const std::string st = h.request("status");
  EXPECT_EQ("defaults", field(st, "cal")) << st;
  EXPECT_EQ("0", field(st, "cal_seq")) << st;
  EXPECT_TRUE(same(values_of(meeso::config_defaults()), values_of(h.due.fw().config())));
}

TEST(CalBoot, SaveResetRestoresExactlyTheCalibration) {
  Harness h;
  apply(h, kCalA);
  ASSERT_TRUE(starts(h.request("set sine.amplitude_v 1.5"), "ok "));  // not a calibration value
  h.step(2);
  const CalValues saved = values_of(h.due.fw().config());
  ASSERT_EQ(11, differing(saved, values_of(meeso::config_defaults())));
  EXPECT_EQ("ok save cal_seq=1", save(h));
  EXPECT_EQ("flash", field(h.request("status"), "cal"));
  h.due.reset();  // a reset (and a power cycle) keeps the flash
  h.step(2);
  EXPECT_TRUE(same(saved, values_of(h.due.fw().config())));
  const std::string st = h.request("status");
  EXPECT_EQ("flash", field(st, "cal")) << st;
  EXPECT_EQ("1", field(st, "cal_seq")) << st;
  Harness fresh;
  EXPECT_EQ(fresh.request("get sine.amplitude_v"), h.request("get sine.amplitude_v"))
      << "only the calibration is stored: sine.amplitude_v is back at its default";
  // The next save goes to the other page with the next number; a boot takes it.
  apply(h, kCalB);
  const CalValues second = values_of(h.due.fw().config());
  EXPECT_EQ("ok save cal_seq=2", save(h));
  h.due.reset();
  h.step(2);
  EXPECT_TRUE(same(second, values_of(h.due.fw().config())));
  EXPECT_EQ("2", field(h.request("status"), "cal_seq"));
}

TEST(CalBoot, SaveIsRefusedUnlessOffAndChangesNothing) {
  Harness h;
  apply(h, kCalA);
  ASSERT_TRUE(starts(h.request("dc 0.5"), "ok dc"));
  h.step(2);
  const uint32_t steps_before = h.due.board().flash().steps();
  const std::string r = save(h);
  EXPECT_TRUE(starts(r, "err 10 E_SAVE mode=dc")) << r;
  EXPECT_EQ(steps_before, h.due.board().flash().steps()) << "nothing written";
  EXPECT_EQ("defaults", field(h.request("status"), "cal"));
  EXPECT_TRUE(starts(h.request("save now"), "err 2 E_ARG")) << "save takes no arguments";
  ASSERT_TRUE(starts(h.request("off"), "ok off"));
  h.step(2);
  EXPECT_EQ("ok save cal_seq=1", save(h));
}

TEST(CalBoot, AFlashErrorIsReportedAndTheOldRecordStays) {
  Harness h;
  apply(h, kCalA);
  ASSERT_EQ("ok save cal_seq=1", save(h));
  apply(h, kCalB);
  h.due.board().flash().cut_power_after(5);  // the controller stops answering mid-write
  const std::string r = save(h);
  EXPECT_TRUE(starts(r, "err 10 E_SAVE flash write failed")) << r;
  EXPECT_EQ("1", field(h.request("status"), "cal_seq")) << "the status still names record 1";
}

TEST(CalBoot, ARecordOutsideTheParameterRangesIsNotLoaded) {
  Harness h;
  meeso::StoredCal c = meeso::stored_from_config(meeso::config_defaults());
  c.cal.w_xx = 5.0f;  // cal.w_xx allows [-1, 1]
  uint8_t page[meeso::FlashPages::kPageBytes];
  meeso::CalStore::encode(c, 9, page);
  ASSERT_TRUE(h.due.board().flash().erase_write(0, page));
  h.due.reset();
  h.step(2);
  EXPECT_EQ("defaults", field(h.request("status"), "cal"));
  EXPECT_TRUE(same(values_of(meeso::config_defaults()), values_of(h.due.fw().config())));
  // And a degenerate output calibration (both codes equal) neither.
  c = meeso::stored_from_config(meeso::config_defaults());
  c.cal_code_b = c.cal_code_a;
  meeso::CalStore::encode(c, 10, page);
  ASSERT_TRUE(h.due.board().flash().erase_write(1, page));
  h.due.reset();
  h.step(2);
  EXPECT_EQ("defaults", field(h.request("status"), "cal"));
}

// The power cut: `before` saves made first (0 = blank flash, old = defaults).
void cut_every_step(int before) {
  // A save's record is whole once the erase and the words holding its
  // kRecordBytes are programmed; the rest of the page is erased anyway.
  const int32_t complete = 1 + static_cast<int32_t>((meeso::CalStore::kRecordBytes + 3) / 4);
  const int32_t steps = static_cast<int32_t>(EmulFlash::kStepsPerWrite);
  int saw_old = 0, saw_new = 0;
  for (int32_t done = 0; done <= steps; ++done) {
    Harness h;
    if (before >= 1) {
      apply(h, kCalA);
      ASSERT_EQ("ok save cal_seq=1", save(h));
    }
    if (before >= 2) {
      apply(h, kCalB);
      ASSERT_EQ("ok save cal_seq=2", save(h));
      apply(h, kCalA);
      ASSERT_EQ("ok save cal_seq=3", save(h));  // both pages hold a record now
    }
    const CalValues old_cal = values_of(h.due.fw().config());
    const char* const old_seq = before == 0 ? "0" : before == 1 ? "1" : "3";
    const char* const new_seq = before == 0 ? "1" : before == 1 ? "2" : "4";
    apply(h, kCalB);
    // The new calibration differs from the old in every value, so a boot on a
    // mix of the two would be caught by both comparisons below.
    const CalValues new_cal = values_of(h.due.fw().config());
    ASSERT_EQ(11, differing(old_cal, new_cal)) << "before " << before;
    h.due.board().flash().cut_power_after(done);
    const std::string r = save(h);
    if (done >= steps) {
      EXPECT_EQ(std::string("ok save cal_seq=") + new_seq, r);
    } else {
      EXPECT_TRUE(starts(r, "err 10 E_SAVE")) << "cut " << done << ": " << r;
    }
    // Power comes back: a fresh firmware boots on the same flash.
    h.due.board().flash().power_on();
    meeso::Firmware fresh(h.due.board());
    const CalValues fresh_cal = values_of(fresh.config());
    h.due.reset();  // and the bench's firmware, to ask its status
    h.step(2);
    const CalValues booted = values_of(h.due.fw().config());
    ASSERT_TRUE(same(fresh_cal, booted)) << "cut " << done;
    const std::string st = h.request("status");
    const bool is_new = same(booted, new_cal);
    const bool is_old = same(booted, old_cal);
    ASSERT_TRUE(is_new || is_old) << "before " << before << " cut " << done << ": neither exactly the old nor exactly the new calibration";
    if (done >= complete) {
      EXPECT_TRUE(is_new) << "before " << before << " cut " << done;
      EXPECT_EQ("flash", field(st, "cal")) << st;
      EXPECT_EQ(new_seq, field(st, "cal_seq")) << "cut " << done << ": " << st;
    } else {
      EXPECT_TRUE(is_old) << "before " << before << " cut " << done;
      EXPECT_EQ(before == 0 ? "defaults" : "flash", field(st, "cal")) << "cut " << done << ": " << st;
      EXPECT_EQ(old_seq, field(st, "cal_seq")) << "cut " << done << ": " << st;
    }
    saw_new += is_new;
    saw_old += is_old;
    // The store still works after the cut: a save lands and a boot loads it.
    apply(h, kCalA);
    const CalValues again = values_of(h.due.fw().config());
    ASSERT_TRUE(starts(save(h), "ok save cal_seq=")) << "cut " << done;
    h.due.reset();
    h.step(2);
    EXPECT_TRUE(same(again, values_of(h.due.fw().config()))) << "cut " << done;
  }
  // Every step was cut: the erase, each of the 64 words, and once after the last.
  EXPECT_EQ(complete, saw_old);
  EXPECT_EQ(steps + 1 - complete, saw_new);
}

TEST(CalBoot, PowerCutAtEveryStepOfASaveFromBlankFlash) { cut_every_step(0); }
TEST(CalBoot, PowerCutAtEveryStepOfASaveOverOneRecord) { cut_every_step(1); }
TEST(CalBoot, PowerCutAtEveryStepOfASaveOverTwoRecords) { cut_every_step(2); }

}  // namespace
