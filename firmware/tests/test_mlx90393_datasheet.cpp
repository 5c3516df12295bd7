// The points where the emulator used to depart from the MLX90393 datasheet,
// each tested against the datasheet's own numbers (docs/reference/mlx90393.md gives the
// section of the datasheet each one comes from), and the driver behaviour
// those points force: power-loss detection without RS, and the headroom of the
// default gain/resolution at the documented sensor placement.
#include <gtest/gtest.h>

#include <functional>

#include "i2c_emul_bus.h"
#include "mlx90393_driver.h"
#include "mlx90393_emul.h"
#include "mlx90393_regs.h"
#include "test_mlx90393_rig.h"

namespace meeso {
namespace {

using namespace mlx;

// Hand-driven chip on a clock-less bus (times in us).
struct Chip : testing_mlx::HandChip {
  Chip() : HandChip(3) { emul.set_noise_ut(0.0f); }
  // One X-only single measurement of a constant field bx; returns the raw word.
  uint16_t measure_x(uint64_t t_us, float bx_ut) {
    emul.set_field_ut(0, bx_ut, 0.0f, 0.0f);
    one(t_us, kCmdSm | kAxisX);
    uint8_t d[2] = {0, 0};
    one(t_us + 5000, kCmdRm | kAxisX, d, 2);
    return static_cast<uint16_t>((d[0] << 8) | d[1]);
  }
  void config(uint16_t conf0, uint16_t conf1, uint16_t conf2) {
    wr(0, kRegConf0, conf0);
    wr(0, kRegConf1, conf1);
    wr(0, kRegConf2, conf2);
  }
};

// --- A3: RS is set in the answer to RT only -----------------------------------

TEST(MlxDatasheet, RsOnlyInTheAnswerToRt) {
  Chip c;
  // A driver that starts with EX (as most do) sees a clean status after power-up.
  const uint8_t ex = c.one(0, kCmdEx);
  EXPECT_EQ(I2cStatus::kOk, c.last);
  EXPECT_FALSE(ex & kStatusRs);
  EXPECT_FALSE(ex & kStatusError);
  EXPECT_TRUE(c.one(100, kCmdRt) & kStatusRs);
  EXPECT_FALSE(c.one(3000, kCmdNop) & kStatusRs);  // only that one answer
  c.emul.set_fault(EmulFault::kSensorReset, true);  // a supply glitch is not an RT
  EXPECT_FALSE(c.one(4000, kCmdNop) & kStatusRs);
}

// --- A6: the sensitivity table, not RES0 x 2^RES --------------------------------

TEST(MlxDatasheet, SensitivityComesFromTheTable) {
  // GAIN 6, RES 1: the table says 0.401 uT/LSB (2 x 0.200 would be 0.400).
  Chip c;
  c.config(conf0_word(6), 0, conf2_word(0, 2, 1, 0));
  EXPECT_EQ(10000, decode_raw(c.measure_x(0, 4010.0f), 1));  // 4010 / 0.401; 0.400 gives 10025
  // GAIN 1, RES 3: 4.840 (8 x 0.601 would be 4.808).
  Chip d;
  d.config(conf0_word(1), 0, conf2_word(0, 2, 3, 0));
  EXPECT_EQ(2000, decode_raw(d.measure_x(0, 9680.0f), 3));  // 9680 / 4.840; 4.808 gives 2013
  // The driver decodes with the same table.
  EXPECT_FLOAT_EQ(0.401f, lsb_xy_ut(6, 1));
  EXPECT_FLOAT_EQ(4.840f, lsb_xy_ut(1, 3));
  EXPECT_FLOAT_EQ(2.581f, lsb_z_ut(6, 3));
}

// --- A5: the output range --------------------------------------------------------

TEST(MlxDatasheet, OutputRangeIs22000AtRes2And11000AtRes3) {
  Chip c;
  c.config(conf0_word(7), 0, conf2_word(0, 2, 2, 0));
  EXPECT_EQ(0x8000 + 22000, c.measure_x(0, 20000.0f));    // 33278 counts asked for
  EXPECT_EQ(0x8000 - 22000, c.measure_x(10000, -20000.0f));
  EXPECT_EQ(0x8000 + 21000, c.measure_x(20000, 21000.0f * 0.601f));  // inside: exact
  Chip d;
  d.config(conf0_word(7), 0, conf2_word(0, 2, 3, 0));
  EXPECT_EQ(0x4000 + 11000, d.measure_x(0, 20000.0f));
  EXPECT_EQ(0x4000 - 11000, d.measure_x(10000, -20000.0f));
}

// --- A5: TCMP_EN switches every RES to offset binary around 0x8000 --------------

TEST(MlxDatasheet, TcmpEnGivesOffsetBinaryAtEveryRes) {
  for (uint8_t res = 0; res < 4; ++res) {
    Chip c;
    c.config(conf0_word(7), kTcmpEnBit, conf2_word(0, 2, res, 0));
    const float lsb = lsb_xy_ut(7, res);
    EXPECT_EQ(0x8000, c.measure_x(0, 0.0f)) << "res " << int(res);
    EXPECT_EQ(0x8000 - 1000, c.measure_x(10000, -1000.0f * lsb)) << "res " << int(res);
    EXPECT_EQ(-1000, decode_raw(0x8000 - 1000, res, true));
  }
  // Without TCMP_EN the same field at RES 0 is two's complement.
  Chip c;
  c.config(conf0_word(7), 0, conf2_word(0, 2, 0, 0));
  EXPECT_EQ(static_cast<uint16_t>(-1000), c.measure_x(0, -150.0f));
}

// --- A6: HALLCONF selects the table ----------------------------------------------

TEST(MlxDatasheet, HallconfZeroUsesItsOwnTableOthersAreFlagged) {
  Chip c;
  c.config(static_cast<uint16_t>(0x0 | (7u << kGainShift)), 0, conf2_word(0, 2, 0, 0));
  EXPECT_EQ(10000, decode_raw(c.measure_x(0, 1570.0f), 0));  // HALLCONF 0x0, GAIN 7: 0.157 uT/LSB
  EXPECT_EQ(0u, c.emul.unsupported_settings());
  Chip d;
  d.config(static_cast<uint16_t>(0x5 | (7u << kGainShift)), 0, conf2_word(0, 2, 0, 0));
  d.measure_x(0, 100.0f);
  EXPECT_EQ(1u, d.emul.unsupported_settings()) << "no datasheet table for HALLCONF 0x5";
}

// --- A7: the forbidden OSR/DIG_FILT pairs ---------------------------------------

TEST(MlxDatasheet, ForbiddenOsrDigFiltPairsAreFlagged) {
  const uint8_t pairs[3][2] = {{0, 0}, {0, 1}, {1, 0}};
  for (const auto& p : pairs) {
    Chip c;
    c.config(conf0_word(7), 0, conf2_word(p[0], p[1], 0, 0));
    c.measure_x(0, 10.0f);
    EXPECT_EQ(1u, c.emul.forbidden_conversions()) << int(p[0]) << "/" << int(p[1]);
  }
  Chip ok;
  ok.config(conf0_word(7), 0, conf2_word(0, 2, 0, 0));
  ok.measure_x(0, 10.0f);
  EXPECT_EQ(0u, ok.emul.forbidden_conversions());
}

TEST(MlxDatasheet, TheDriverNeverAsksForAForbiddenPair) {
  testing_mlx::Rig r;
  for (int i = 0; i < 300; ++i) r.tick();
  ASSERT_GT(r.drv.samples(), 100u);
  EXPECT_EQ(0u, r.emul.forbidden_conversions());
  EXPECT_EQ(0u, r.emul.unsupported_settings());
}

// --- A4: registers 0x20..0x3F ----------------------------------------------------

TEST(MlxDatasheet, MelexisAreaIsReadableNotWritableNotStored) {
  Chip c;
  uint16_t tref = 0;
  const uint8_t st = c.rr(0, kRegTref, &tref);
  EXPECT_FALSE(st & kStatusError);
  EXPECT_EQ(2, status_data_bytes(st));
  // RIOT's formula 35 degC + (T - TREF) / 45.2 and 46244 LSB at 25 degC agree.
  EXPECT_EQ(46244 + 452, tref);
  uint16_t v = 0;
  for (uint8_t reg = 0x20; reg < 0x40; ++reg) {
    EXPECT_FALSE(c.rr(100, reg, &v) & kStatusError) << int(reg);
  }
  EXPECT_TRUE(c.wr(200, 0x30, 0x1234) & kStatusError);
  c.rr(300, 0x30, &v);
  EXPECT_NE(0x1234, v);
}

// --- A2: busy after RT and HS ----------------------------------------------------

TEST(MlxDatasheet, RtAndHsLeaveTheChipBusy) {
  Chip c;
  c.one(0, kCmdRt);  // the chip has it at 47.5 us
  c.one(1000, kCmdNop);
  EXPECT_EQ(I2cStatus::kNak, c.last) << "1 ms after RT: still resetting";
  c.one(1700, kCmdNop);
  EXPECT_EQ(I2cStatus::kOk, c.last) << "after the 1.6 ms POR bound";
  c.one(2000, kCmdHs);
  c.one(12000, kCmdNop);
  EXPECT_EQ(I2cStatus::kNak, c.last) << "10 ms into the store";
  c.one(17100, kCmdNop);
  EXPECT_EQ(I2cStatus::kOk, c.last);
  EXPECT_EQ(2u, c.emul.busy_naks());
}

// --- the driver: a chip that lost power, with no RS to say so ------------------

void warm_up(testing_mlx::Rig& r) {
  for (int i = 0; i < 100; ++i) r.tick();
  ASSERT_TRUE(r.drv.streaming());
}

TEST(MlxDatasheetDriver, PowerLossDuringAConversionIsDetectedAtTheNextRead) {
  testing_mlx::Rig r;
  warm_up(r);
  const uint16_t conf0 = r.emul.reg(kRegConf0);
  ASSERT_NE(kConf0Default, conf0) << "the test needs a gain other than the NV default";
  const uint32_t reinits = r.drv.reinits();
  r.emul.set_fault(EmulFault::kSensorReset, true);  // RAM from NV, idle, no RS
  ASSERT_EQ(kConf0Default, r.emul.reg(kRegConf0));
  for (int i = 0; i < 20; ++i) {
    r.tick();
    EXPECT_EQ(0u, r.drv.faults()) << i;
  }
  EXPECT_EQ(1u, r.drv.power_losses());
  EXPECT_EQ(reinits + 1, r.drv.reinits());
  EXPECT_EQ(conf0, r.emul.reg(kRegConf0)) << "the driver's settings are back on the chip";
  EXPECT_TRUE(r.drv.streaming());
}

TEST(MlxDatasheetDriver, PowerLossBetweenReadAndStartIsCaughtByThePeriodicCheck) {
  testing_mlx::Rig r;
  warm_up(r);
  const uint16_t conf0 = r.emul.reg(kRegConf0);
  // The chip resets right after answering an RM, so the SM of the same step
  // goes to a chip running its NV settings: every later RM succeeds.
  bool done = false;
  r.filter.mutate = [&](uint8_t cmd, uint8_t*, uint8_t) {
    if (!done && cmd == (kCmdRm | kAxisXY)) {
      done = true;
      r.emul.set_fault(EmulFault::kSensorReset, true);
    }
  };
  const uint32_t bound_ticks = (Mlx90393Driver::kVerifyEverySamples + 2) * r.drv.sample_period_ticks() + 5;
  uint32_t ticks = 0;
  while (r.drv.power_losses() == 0 && ticks < 4 * bound_ticks) {
    r.tick();
    ++ticks;
  }
  EXPECT_TRUE(done);
  EXPECT_EQ(1u, r.drv.power_losses());
  EXPECT_LE(ticks, bound_ticks);
  for (int i = 0; i < 10; ++i) r.tick();
  EXPECT_EQ(conf0, r.emul.reg(kRegConf0));
  EXPECT_EQ(0u, r.drv.faults());
}

TEST(MlxDatasheetDriver, AChipThatRefusesRegisterReadsMidConversionIsCheckedWhenIdle) {
  testing_mlx::Rig r;
  // An RR answered while a conversion runs gets ERROR (the datasheet does not
  // say the chip serves it): the driver moves its check to the idle slot.
  r.filter.mutate = [&](uint8_t cmd, uint8_t* rx, uint8_t) {
    if (cmd == kCmdRr && (rx[0] & kStatusSm)) rx[0] |= kStatusError;
  };
  for (int i = 0; i < 300; ++i) r.tick();
  ASSERT_TRUE(r.drv.streaming());
  EXPECT_EQ(0u, r.drv.faults());
  r.emul.set_fault(EmulFault::kSensorReset, true);
  for (int i = 0; i < 20; ++i) r.tick();
  EXPECT_EQ(1u, r.drv.power_losses());
  EXPECT_EQ(0u, r.drv.faults());
}

// --- headroom at the documented sensor placement --------------------------------

TEST(MlxDatasheetDriver, DefaultRangeHasTwiceTheHeadroomOfThePlacementField) {
  // docs/simulation.md (sensor placement): chip X +-1436 uT, Y +-1744 uT around
  // a background of (18, -32) uT, so |B| per axis stays under 1800 uT
  // (sim/tests/test_sensor_headroom.py keeps the model to that bound).
  const float placement_max_ut = 1800.0f;
  uint8_t g = 0, r = 0;
  ASSERT_TRUE(Mlx90393Driver::select_gain_res(5000.0f, &g, &r));  // sensor.range_ut default
  // The datasheet's sensitivity and output range, typed in here: GAIN 6 RES 0 is
  // 0.200 uT/LSB over +-32767 counts = 6553 uT.
  const float table_xy[8] = {0.751f, 0.601f, 0.451f, 0.376f, 0.300f, 0.250f, 0.200f, 0.150f};
  ASSERT_EQ(0, r) << "RES 0 expected at the default range";
  const float full_scale_ut = table_xy[g] * 32767.0f;
  EXPECT_GE(full_scale_ut, 2.0f * placement_max_ut) << "GAIN " << int(g);
  // And a chip actually delivers it: the placement's peak field, unclipped.
  testing_mlx::Rig rig;
  rig.emul.set_noise_ut(0.0f);
  rig.emul.set_field_ut(0, 2.0f * placement_max_ut, -2.0f * placement_max_ut, 0.0f);
  ASSERT_GT(rig.ticks_to_sample(30), 0);
  EXPECT_NEAR(2.0f * placement_max_ut, rig.last.bx_ut, 0.2f);
  EXPECT_NEAR(-2.0f * placement_max_ut, rig.last.by_ut, 0.2f);
}

}  // namespace
}  // namespace meeso
