// The MLX90393 driver against the register-level emulator: configuration,
// init sequence, pacing, timestamps, every fault and its recovery. Expected
// numbers come from docs/reference/mlx90393.md (§6/§7; a tag An below is
// its §n) and the I2C model (22.5 us per byte), worked by hand in comments.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware.h"
#include "mlx90393_regs.h"
#include "test_mlx90393_rig.h"

namespace meeso {
namespace {

using testing_mlx::FilterBus;
using testing_mlx::Rig;
using testing_mlx::RotatingField;

SensorConfig cfg_of(uint8_t osr, uint8_t df, float range_ut, uint8_t addr = 0x0C) {
  SensorConfig c;
  c.address = addr;
  c.osr = osr;
  c.dig_filt = df;
  c.range_ut = range_ut;
  return c;
}

// Stream until the first sample plus `extra` ticks.
void warm_up(Rig& r, int extra = 10) {
  ASSERT_GT(r.ticks_to_sample(50), 0);
  for (int i = 0; i < extra; ++i) r.tick();
  ASSERT_EQ(r.drv.faults(), 0u);
  ASSERT_TRUE(r.drv.streaming());
}

// ---------------------------------------------------------------- config ---

TEST(MlxDriverConfig, LegalAndIllegalConfigurations) {
  EXPECT_TRUE(Mlx90393Driver::config_valid(cfg_of(0, 2, 5000)));
  EXPECT_TRUE(Mlx90393Driver::config_valid(cfg_of(3, 7, 100)));
  EXPECT_TRUE(Mlx90393Driver::config_valid(cfg_of(2, 0, 50000, 0x18)));
  // A7: (0,0), (0,1), (1,0) are not permitted.
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 0, 5000)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 1, 5000)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(1, 0, 5000)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(4, 2, 5000)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 8, 5000)));
  // Ranges no gain/resolution can hold, and nonsense.
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 2, 0.0f)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 2, -10.0f)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 2, std::numeric_limits<float>::quiet_NaN())));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 2, std::numeric_limits<float>::infinity())));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 2, 1.0e6f)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 2, 5000, 0x00)));
  EXPECT_FALSE(Mlx90393Driver::config_valid(cfg_of(0, 2, 5000, 0x78)));
  Mlx90393Driver d;
  EXPECT_FALSE(d.configure(cfg_of(0, 2, 5000), 0));  // a zero age bound is not a bound
  EXPECT_TRUE(d.configure(cfg_of(0, 2, 5000), 20));
}

TEST(MlxDriverConfig, GainAndResolutionWorkedExamples) {
  uint8_t g = 99, r = 99;
  // 5000 uT needs >= 6250 uT full scale: GAIN 7 RES 0 gives 0.150 x 32767 = 4915 (too
  // small); GAIN 6 RES 0 gives 0.200 x 32767 = 6553 -> the smallest LSB that fits.
  ASSERT_TRUE(Mlx90393Driver::select_gain_res(5000.0f, &g, &r));
  EXPECT_EQ(g, 6);
  EXPECT_EQ(r, 0);
  // 50000 uT needs 62500: RES 0/1 top out at 24608 / 49216; RES 2 GAIN 1 = 4 x 0.601 x
  // 32767 = 78776 (GAIN 2: 59112, too small); RES 3 GAIN 1 has a coarser LSB.
  ASSERT_TRUE(Mlx90393Driver::select_gain_res(50000.0f, &g, &r));
  EXPECT_EQ(g, 1);
  EXPECT_EQ(r, 2);
  // 100 uT: the finest setting, GAIN 7 RES 0.
  ASSERT_TRUE(Mlx90393Driver::select_gain_res(100.0f, &g, &r));
  EXPECT_EQ(g, 7);
  EXPECT_EQ(r, 0);
}

TEST(MlxDriverConfig, SelectionNeverClipsAndIsFinestOverTheWholeRange) {
  // The datasheet's XY row (A6) and RES scaling, evaluated independently here.
  const double xy[8] = {0.751, 0.601, 0.451, 0.376, 0.300, 0.250, 0.200, 0.150};
  for (double range = 100.0; range <= 50000.0; range *= 1.01) {
    uint8_t g = 0, r = 0;
    ASSERT_TRUE(Mlx90393Driver::select_gain_res(static_cast<float>(range), &g, &r)) << range;
    const double lsb = xy[g] * (1 << r);
    const double fs = (r == 3 ? 16383.0 : 32767.0) * lsb;
    EXPECT_GE(fs, 1.25 * range * (1.0 - 1e-6)) << range;
    for (int rr = 0; rr < 4; ++rr) {
      for (int gg = 0; gg < 8; ++gg) {
        const double l2 = xy[gg] * (1 << rr);
        const double f2 = (rr == 3 ? 16383.0 : 32767.0) * l2;
        if (f2 >= 1.25 * range * (1.0 + 1e-6)) {
          EXPECT_GE(l2, lsb * (1.0 - 1e-6)) << range;
        }
      }
    }
  }
}

TEST(MlxDriverConfig, FieldAtRangeIsReadBackUnclipped) {
  for (float range : {100.0f, 1000.0f, 5000.0f, 20000.0f, 50000.0f}) {
    Rig r;
    r.emul.set_noise_ut(0.0f);
    ASSERT_TRUE(r.drv.configure(cfg_of(0, 2, range), 1000));
    r.emul.set_field_ut(0, range, -range, 0.0f);
    ASSERT_GT(r.ticks_to_sample(50), 0) << range;
    const float lsb = r.drv.lsb_xy_ut();
    EXPECT_NEAR(r.last.bx_ut, range, lsb) << range;
    EXPECT_NEAR(r.last.by_ut, -range, lsb) << range;
  }
}

// ------------------------------------------------------------------ init ---

TEST(MlxDriverInit, SequenceToStreaming) {
  Rig r;
  int first = -1;
  for (int i = 1; i <= 30 && first < 0; ++i) {
    EXPECT_EQ(r.drv.faults(), 0u);
    if (r.tick()) first = i;
  }
  ASSERT_GT(first, 0);
  EXPECT_LE(first, 10);
  EXPECT_TRUE(r.drv.streaming());
  EXPECT_EQ(r.drv.reinits(), 1u);
  const std::vector<uint8_t> want = {0x80, 0xF0, 0x60, 0x60, 0x60, 0x50, 0x50, 0x50, 0x60, 0x50, 0x36};
  ASSERT_GE(r.filter.commands.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(r.filter.commands[i], want[i]) << i;
  // >= 2 ms between the RT and the first register write (A2).
  EXPECT_GE(r.filter.start_ns[2] - r.filter.start_ns[1], 2000000u);
  // The chip holds what the driver chose: HALLCONF 0xC, GAIN 6 (5000 uT), OSR 0,
  // DIG_FILT 2, RES 0 -> reg0 0x006C, reg2 0x0008; the probe landed in 0x0A.
  EXPECT_EQ(r.emul.reg(0), 0x006C);
  EXPECT_EQ(r.emul.reg(2), 0x0008);
  EXPECT_EQ(r.emul.reg(0x0A), static_cast<uint16_t>(Mlx90393Driver::kProbePattern ^ 0x0101));
  EXPECT_LE(r.max_transfers_per_step, 4u);
  // The longest init step, three WRs: 3 x (117.5 + 50) us = 502.5 us of bus time.
  EXPECT_EQ(r.max_bus_ns_per_step, 502500u);
}

TEST(MlxDriverInit, IllegalConfigureChangesNothing) {
  Rig r;
  warm_up(r);
  const float lsb = r.drv.lsb_xy_ut();
  const uint32_t reinits = r.drv.reinits();
  EXPECT_FALSE(r.drv.configure(cfg_of(0, 1, 5000), 20));
  EXPECT_FALSE(r.drv.configure(cfg_of(0, 2, 1.0e7f), 20));
  EXPECT_EQ(r.drv.lsb_xy_ut(), lsb);
  int samples = 0;
  for (int i = 0; i < 20; ++i) samples += r.tick();
  EXPECT_EQ(r.drv.reinits(), reinits);
  EXPECT_EQ(samples, 10);
  EXPECT_EQ(r.emul.reg(2), 0x0008);
}

TEST(MlxDriverInit, NewConfigReinitialisesAndApplies) {
  Rig r;
  warm_up(r);
  const uint32_t reinits = r.drv.reinits();
  EXPECT_TRUE(r.drv.configure(cfg_of(0, 2, 5000), 50));  // same sensor settings: no re-init
  r.tick();
  EXPECT_EQ(r.drv.reinits(), reinits);
  r.emul.set_field_ut(r.clock.now_us(), 30000.0f, 12000.0f, 0.0f);
  ASSERT_TRUE(r.drv.configure(cfg_of(0, 2, 50000), 50));
  ASSERT_GT(r.ticks_to_sample(30), 0);
  EXPECT_EQ(r.drv.reinits(), reinits + 1);
  // GAIN 1, RES 2 (see the worked example): reg0 0x001C, RES bits 2 on X, Y, Z.
  EXPECT_EQ(r.emul.reg(0), 0x001C);
  EXPECT_EQ(r.emul.reg(2), 0x0008 | (2 << 5) | (2 << 7) | (2 << 9));
  EXPECT_NEAR(r.last.bx_ut, 30000.0f, 4 * 2.404f);
  EXPECT_NEAR(r.last.by_ut, 12000.0f, 4 * 2.404f);
}

// ------------------------------------------------------ pacing and time ---

TEST(MlxDriverPacing, FiveHundredHertzAtOsr0DigFilt2) {
  Rig r;
  EXPECT_EQ(r.drv.sample_period_ticks(), 2u);  // 1718 us SM + ~240 us of bus < 2 ticks
  warm_up(r);
  int samples = 0;
  for (int i = 0; i < 1000; ++i) samples += r.tick();
  EXPECT_EQ(samples, 500);
  EXPECT_EQ(r.drv.not_ready(), 0u);
  EXPECT_EQ(r.emul.not_ready(), 0u);
  EXPECT_EQ(r.emul.double_reads(), 0u);
  EXPECT_LE(r.max_transfers_per_step, 4u);
  // Streaming steps: RM (190 us) + SM (100 us) at most.
  r.max_bus_ns_per_step = 0;
  for (int i = 0; i < 100; ++i) r.tick();
  EXPECT_EQ(r.max_bus_ns_per_step, 290000u);
}

TEST(MlxDriverPacing, SlowerSettingsAndTheAgeFloor) {
  {
    // OSR 1 / DF 1: TCONVM 579 us, X+Y SM 696 + 1158 + 120 = 1974 us -> 3 ticks.
    Rig r;
    ASSERT_TRUE(r.drv.configure(cfg_of(1, 1, 5000), 20));
    EXPECT_EQ(r.drv.sample_period_ticks(), 3u);
    warm_up(r);
    int samples = 0;
    for (int i = 0; i < 300; ++i) samples += r.tick();
    EXPECT_EQ(samples, 100);
  }
  {
    // OSR 3 / DF 7: TCONVM 66627 us, X+Y 134070 us -> 135 ticks, beyond the 20 ms
    // stale bound: the bound widens to one period + one tick instead of faulting.
    Rig r;
    ASSERT_TRUE(r.drv.configure(cfg_of(3, 7, 5000), 20));
    EXPECT_EQ(r.drv.sample_period_ticks(), 135u);
    EXPECT_EQ(r.drv.stale_limit_us(), 136000u);
    int samples = 0;
    for (int i = 0; i < 1500; ++i) {
      samples += r.tick();
      ASSERT_EQ(r.drv.faults(), 0u) << i;
    }
    EXPECT_GE(samples, 10);
    EXPECT_LE(samples, 11);
  }
}

TEST(MlxDriverTime, TimestampIsTheMiddleOfTheXYWindow) {
  Rig r;
  warm_up(r);
  // SM at step T, after the RM (1 + 5 bytes: 50 + 140 us) and its own command
  // byte (2.5 + 2 x 22.5 = 47.5 us): t_cmd = T + 237.5 us; X+Y middle = t_cmd +
  // 264 + 432 + 451 = T + 1384.5 -> 1385 us. The sample comes 2 ticks later.
  int checked = 0;
  for (int n = 0; n < 20; ++n) {
    if (r.tick()) {
      EXPECT_EQ(r.last.t_us, r.last_step_us - 2000u + 1385u);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 10);
}

TEST(MlxDriverTime, AnglesAtTheTimestampAreUnbiased) {
  Rig r;
  r.emul.set_noise_ut(0.0f);
  RotatingField field(4000.0, 4.0);  // the fastest rate of the acceptance set
  r.emul.set_field_source(&field);
  ASSERT_GT(r.ticks_to_sample(50), 0);
  double sum = 0.0, worst = 0.0;
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    if (!r.tick()) continue;
    const double meas = std::atan2(r.last.by_ut, r.last.bx_ut);
    double err = meas - field.angle_at(static_cast<double>(r.last.t_us));
    err = std::remainder(err, 2.0 * M_PI);
    sum += err;
    worst = std::max(worst, std::fabs(err));
    ++n;
  }
  ASSERT_GT(n, 900);
  const double deg = 180.0 / M_PI;
  // X and Y are half a TCONVM (225.5 us) either side: at 4 Hz a +-0.32 deg ripple
  // at twice the angle, zero on average. A 1 ms timestamp error would be 1.44 deg.
  EXPECT_LT(worst * deg, 0.4);
  EXPECT_LT(std::fabs(sum / n) * deg, 0.02);
}

// ---------------------------------------------------------------- faults ---

struct BusFaultCase {
  EmulFault fault;
  uint32_t bit;
};

class MlxDriverBusFault : public ::testing::TestWithParam<BusFaultCase> {};

TEST_P(MlxDriverBusFault, DetectedInTheFirstStepAndRecovers) {
  const BusFaultCase k = GetParam();
  Rig r;
  warm_up(r);
  const uint32_t reinits = r.drv.reinits();
  apply_native_fault(r.bus, r.emul, static_cast<int>(k.fault), true);
  r.tick();
  EXPECT_EQ(r.drv.faults(), k.bit);  // the very step that first met the fault
  EXPECT_FALSE(r.drv.streaming());
  // While faulted: no samples, at most one retry every 50 ms, still a few transactions max.
  const size_t before = r.filter.commands.size();
  int samples = 0;
  for (int i = 0; i < 300; ++i) samples += r.tick();
  EXPECT_EQ(samples, 0);
  EXPECT_EQ(r.drv.faults(), k.bit);
  const size_t attempts = r.filter.commands.size() - before;
  EXPECT_GE(attempts, 5u);  // 300 ms / 50 ms retries, one failing transaction each
  EXPECT_LE(attempts, 7u);
  apply_native_fault(r.bus, r.emul, static_cast<int>(k.fault), false);
  const int t = r.ticks_to_healthy_sample(100);
  ASSERT_GT(t, 0);
  EXPECT_LE(t, 50 + 10);
  EXPECT_EQ(r.drv.faults(), 0u);
  EXPECT_TRUE(r.drv.streaming());
  EXPECT_GT(r.drv.reinits(), reinits);
  EXPECT_EQ(r.emul.reg(0), 0x006C);  // an unplugged chip came back at defaults and was set up again
  EXPECT_LE(r.max_transfers_per_step, 4u);
}

INSTANTIATE_TEST_SUITE_P(All, MlxDriverBusFault,
                         ::testing::Values(BusFaultCase{EmulFault::kNak, kFaultSensorNak},
                                           BusFaultCase{EmulFault::kUnplug, kFaultSensorNak},
                                           BusFaultCase{EmulFault::kStuckBus, kFaultSensorTimeout}));

TEST(MlxDriverFault, BusErrorCountsAsTimeout) {
  Rig r;
  warm_up(r);
  r.filter.force_status = [](uint8_t) { return I2cStatus::kBusError; };
  r.tick();
  EXPECT_EQ(r.drv.faults(), kFaultSensorTimeout);
  r.filter.force_status = nullptr;
  EXPECT_GT(r.ticks_to_healthy_sample(100), 0);
}

TEST(MlxDriverFault, FrozenDataIsStaleWithinTheBound) {
  Rig r;
  warm_up(r);
  r.emul.set_fault(EmulFault::kStale, true);
  // The last live sample is at most 2 ticks old; frozen pairs do not count, so the
  // 20 ms bound expires 20-22 ticks later (+1 for the strict '>').
  const int t = r.ticks_to_fault(kFaultSensorStale, 100);
  EXPECT_GE(t, 19);
  EXPECT_LE(t, 23);
  EXPECT_EQ(r.drv.faults(), kFaultSensorStale);
  int samples = 0;
  for (int i = 0; i < 200; ++i) samples += r.tick();
  EXPECT_EQ(samples, 0);  // frozen pairs are never delivered while stale
  EXPECT_EQ(r.drv.faults(), kFaultSensorStale);
  r.emul.set_fault(EmulFault::kStale, false);
  EXPECT_GT(r.ticks_to_healthy_sample(150), 0);
  EXPECT_EQ(r.drv.faults(), 0u);
}

TEST(MlxDriverFault, StaleBoundFollowsTheSupervisorConfig) {
  Rig r;
  ASSERT_TRUE(r.drv.configure(cfg_of(0, 2, 5000), 100));
  warm_up(r);
  r.emul.set_fault(EmulFault::kStale, true);
  const int t = r.ticks_to_fault(kFaultSensorStale, 300);
  EXPECT_GE(t, 99);
  EXPECT_LE(t, 103);
}

TEST(MlxDriverFault, RmNeverReadyIsStale) {
  Rig r;
  warm_up(r);
  r.filter.mutate = [](uint8_t cmd, uint8_t* rx, uint8_t) {
    if ((cmd & 0xF0) == mlx::kCmdRm) rx[0] = mlx::kStatusError | mlx::kStatusSm;
  };
  const uint32_t nr = r.drv.not_ready();
  const int t = r.ticks_to_fault(kFaultSensorStale, 100);
  EXPECT_GE(t, 19);
  EXPECT_LE(t, 23);
  EXPECT_GT(r.drv.not_ready(), nr + 5);
  r.filter.mutate = nullptr;
  EXPECT_GT(r.ticks_to_healthy_sample(150), 0);
}

TEST(MlxDriverFault, WrongDeviceAtBootNeverStreams) {
  Rig r;
  r.emul.set_fault(EmulFault::kWrongId, true);
  const int t = r.ticks_to_fault(kFaultSensorWrongId, 20);
  ASSERT_GT(t, 0);
  EXPECT_LE(t, 6);
  int samples = 0;
  for (int i = 0; i < 200; ++i) {
    samples += r.tick();
    EXPECT_NE(r.drv.faults(), 0u);
  }
  EXPECT_EQ(samples, 0);
  EXPECT_GE(r.drv.reinits(), 4u);  // retried every 50 ms
  r.emul.set_fault(EmulFault::kWrongId, false);
  EXPECT_GT(r.ticks_to_healthy_sample(100), 0);
}

TEST(MlxDriverFault, UserRegisterProbeMismatchIsWrongDevice) {
  // Registers 0..2 read back fine, but the free user word 0x0A does not hold
  // what was written: not the device the driver thinks it is.
  Rig r;
  FilterBus* f = &r.filter;
  r.filter.mutate = [f](uint8_t cmd, uint8_t* rx, uint8_t) {
    if (cmd == mlx::kCmdRr && f->last_tx.size() >= 2 && f->last_tx[1] == mlx::reg_addr_byte(0x0A)) {
      rx[2] ^= 0x01;
    }
  };
  const int t = r.ticks_to_fault(kFaultSensorWrongId, 20);
  ASSERT_GT(t, 0);
  EXPECT_LE(t, 6);
  r.filter.mutate = nullptr;
  EXPECT_GT(r.ticks_to_healthy_sample(100), 0);
}

TEST(MlxDriverFault, WrongDeviceMidStreamIsCaught) {
  Rig r;
  warm_up(r);
  r.emul.set_fault(EmulFault::kWrongId, true);
  // Its status bytes never confirm an SM: persistent errors first, then the
  // register check of the retry names it.
  EXPECT_GT(r.ticks_to_fault(kFaultSensorError, 10), 0);
  EXPECT_GT(r.ticks_to_fault(kFaultSensorWrongId, 80), 0);
}

TEST(MlxDriverFault, SensorResetReinitialisesWithoutAFault) {
  Rig r;
  warm_up(r);
  const uint32_t reinits = r.drv.reinits();
  r.emul.set_fault(EmulFault::kSensorReset, true);
  EXPECT_EQ(r.emul.reg(0), mlx::kConf0Default);
  int first = -1;
  for (int i = 1; i <= 30; ++i) {
    const bool got = r.tick();
    EXPECT_EQ(r.drv.faults(), 0u) << i;
    if (got && first < 0) first = i;
  }
  EXPECT_EQ(r.drv.reinits(), reinits + 1);
  ASSERT_GT(first, 0);
  EXPECT_LE(first, 12);
  EXPECT_EQ(r.emul.reg(0), 0x006C);
}

TEST(MlxDriverFault, PersistentErrorStatus) {
  Rig r;
  warm_up(r);
  r.filter.mutate = [](uint8_t cmd, uint8_t* rx, uint8_t) {
    if ((cmd & 0xF0) != mlx::kCmdRm) rx[0] |= mlx::kStatusError;
  };
  const int t = r.ticks_to_fault(kFaultSensorError, 20);
  ASSERT_GT(t, 0);
  EXPECT_LE(t, 6);  // three ERROR answers in a row
  EXPECT_EQ(r.drv.faults(), kFaultSensorError);
  r.filter.mutate = nullptr;
  EXPECT_GT(r.ticks_to_healthy_sample(100), 0);
}

TEST(MlxDriverFault, OneRejectedSmIsRetriedNotAFault) {
  Rig r;
  warm_up(r);
  int left = 1;
  r.filter.mutate = [&left](uint8_t cmd, uint8_t* rx, uint8_t) {
    if ((cmd & 0xF0) == mlx::kCmdSm && left > 0) {
      rx[0] = static_cast<uint8_t>((rx[0] & ~mlx::kStatusSm) | mlx::kStatusError);
      --left;
    }
  };
  const uint32_t errors = r.drv.errors();
  int samples = 0;
  for (int i = 0; i < 100; ++i) {
    samples += r.tick();
    EXPECT_EQ(r.drv.faults(), 0u);
  }
  EXPECT_EQ(r.drv.errors(), errors + 1);
  EXPECT_GE(samples, 48);
}

TEST(MlxDriverFault, DataCountMismatchIsRejected) {
  Rig r;
  warm_up(r);
  r.filter.mutate = [](uint8_t cmd, uint8_t* rx, uint8_t) {
    if ((cmd & 0xF0) == mlx::kCmdRm) rx[0] = static_cast<uint8_t>(rx[0] & ~mlx::kStatusDMask);  // claims 2 bytes
  };
  int samples = 0;
  int t = -1;
  for (int i = 1; i <= 20 && t < 0; ++i) {
    samples += r.tick();
    if (r.drv.faults() & kFaultSensorError) t = i;
  }
  EXPECT_EQ(samples, 0);
  ASSERT_GT(t, 0);
  EXPECT_LE(t, 7);  // three bad reads, one every 2 ticks
}

TEST(MlxDriverFault, ResetStatusWhileStreamingReinitialises) {
  Rig r;
  warm_up(r);
  const uint32_t reinits = r.drv.reinits();
  int left = 1;
  r.filter.mutate = [&left](uint8_t cmd, uint8_t* rx, uint8_t) {
    if (cmd == mlx::kCmdNop && left > 0) {
      rx[0] |= mlx::kStatusRs;
      --left;
    }
  };
  for (int i = 0; i < 4; ++i) r.tick();
  EXPECT_EQ(r.drv.reinits(), reinits + 1);
  EXPECT_EQ(r.drv.faults(), 0u);
}

TEST(MlxDriverFault, ChipResettingDuringInitIsAnError) {
  Rig r;
  // Every register write answers RS: the chip reboots under the driver's hands.
  r.filter.mutate = [](uint8_t cmd, uint8_t* rx, uint8_t) {
    if (cmd == mlx::kCmdWr) rx[0] |= mlx::kStatusRs;
  };
  const int t = r.ticks_to_fault(kFaultSensorError, 40);
  ASSERT_GT(t, 0);
  EXPECT_LE(t, 3 * 4);  // three attempts of EX/RT + 2 ms wait + WR
  EXPECT_EQ(r.drv.reinits(), 3u);
  r.filter.mutate = nullptr;
  EXPECT_GT(r.ticks_to_healthy_sample(100), 0);
}

}  // namespace
}  // namespace meeso
