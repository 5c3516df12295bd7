// The register-level MLX90393 emulator against the datasheet as restated in
// docs/reference/mlx90393.md (tags A2-A7 = its §2-§7). Commands are sent by
// hand over the emulated bus at chosen times. The datasheet points the
// emulator once got wrong have their own tests in test_mlx90393_datasheet.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "i2c_emul_bus.h"
#include "mlx90393_emul.h"
#include "mlx90393_regs.h"
#include "test_mlx90393_rig.h"

namespace meeso {
namespace {

using namespace mlx;

struct Chip : testing_mlx::HandChip {
  explicit Chip(uint64_t seed = 7) : HandChip(seed) {}

  // Configure OSR 0 / DIG_FILT 2 with the given gain/res.
  void setup(uint8_t gain, uint8_t res) {
    one(0, kCmdNop);
    wr(0, kRegConf0, conf0_word(gain));
    wr(0, kRegConf2, conf2_word(0, 2, res, 0));
  }
};

int16_t word(const uint8_t* d, int i) { return static_cast<int16_t>((d[2 * i] << 8) | d[2 * i + 1]); }
uint16_t uword(const uint8_t* d, int i) { return static_cast<uint16_t>((d[2 * i] << 8) | d[2 * i + 1]); }

TEST(MlxEmul, PowerUpDefaultsWithoutRs) {
  Chip c;
  uint16_t v = 0;
  const uint8_t st = c.rr(0, kRegConf0, &v);
  EXPECT_FALSE(st & kStatusRs);  // RS belongs to the answer to RT only (A3)
  EXPECT_EQ(v & kHallconfMask, 0xC);
  const uint8_t st2 = c.one(10, kCmdNop);
  EXPECT_FALSE(st2 & kStatusRs);
  EXPECT_FALSE(st2 & kStatusError);
}

TEST(MlxEmul, RegisterWriteReadAndBadAddress) {
  Chip c;
  c.setup(7, 0);
  EXPECT_FALSE(c.wr(10, 0x0A, 0xBEEF) & kStatusError);
  uint16_t v = 0;
  const uint8_t st = c.rr(20, 0x0A, &v);
  EXPECT_EQ(v, 0xBEEF);
  EXPECT_EQ(status_data_bytes(st), 2);
  EXPECT_TRUE(c.wr(30, 0x20, 0x1234) & kStatusError);  // the Melexis area is read-only
  const uint8_t short_wr[2] = {kCmdWr, 0x12};
  EXPECT_TRUE(c.cmd(40, short_wr, 2) & kStatusError);
}

TEST(MlxEmul, SingleMeasurementStatusTimingAndReads) {
  Chip c;
  c.setup(7, 0);
  c.emul.set_field_ut(0, 300.0f, -150.0f, 0.0f);
  const uint64_t t0 = 1000;
  const uint8_t st = c.one(t0, kCmdSm | kAxisXY);
  EXPECT_TRUE(st & kStatusSm);
  EXPECT_FALSE(st & kStatusError);
  EXPECT_TRUE(c.one(t0 + 500, kCmdNop) & kStatusSm);  // still converting
  uint8_t d[4] = {0};
  // 1718 us (A7) after the command, not a microsecond earlier.
  uint8_t rm = c.one(t0 + 1717, kCmdRm | kAxisXY, d, 4);
  EXPECT_TRUE(rm & kStatusError);
  EXPECT_EQ(c.emul.not_ready(), 1u);
  rm = c.one(t0 + 1718, kCmdRm | kAxisXY, d, 4);
  EXPECT_FALSE(rm & kStatusError);
  EXPECT_FALSE(rm & kStatusSm);
  EXPECT_EQ(status_data_bytes(rm), 4);
  EXPECT_EQ(word(d, 0), 2000);   // 300 / 0.150
  EXPECT_EQ(word(d, 1), -1000);  // -150 / 0.150
  // Reading the same conversion again: ERROR "already read".
  rm = c.one(t0 + 1800, kCmdRm | kAxisXY, d, 4);
  EXPECT_TRUE(rm & kStatusError);
  EXPECT_EQ(c.emul.double_reads(), 1u);
  EXPECT_EQ(c.emul.conversions(), 1u);
}

TEST(MlxEmul, RmBeforeAnyMeasurementIsError) {
  Chip c;
  c.setup(7, 0);
  uint8_t d[4];
  EXPECT_TRUE(c.one(100, kCmdRm | kAxisXY, d, 4) & kStatusError);
}

TEST(MlxEmul, SecondSmWhileRunningIsRejected) {
  Chip c;
  c.setup(7, 0);
  c.one(0, kCmdSm | kAxisXY);
  const uint8_t st = c.one(200, kCmdSm | kAxisXY);
  EXPECT_TRUE(st & kStatusError);
}

TEST(MlxEmul, DataCountFollowsSelectedQuantities) {
  Chip c;
  c.setup(7, 0);
  c.emul.set_temperature_c(35.0f);
  c.one(0, kCmdSm | kAxisT | kAxisX | kAxisY | kAxisZ);
  uint8_t d[8] = {0};
  const uint8_t st = c.one(3000, kCmdRm | kAxisT | kAxisX | kAxisY | kAxisZ, d, 8);
  EXPECT_EQ(status_data_bytes(st), 8);
  // A5: 46244 LSB at 25 degC, 45.2 LSB/degC -> 46244 + 452 at 35 degC.
  EXPECT_EQ(uword(d, 0), 46696);
  // Asking for Z after measuring X only: only X comes back, D says 2 bytes.
  c.one(4000, kCmdSm | kAxisX);
  const uint8_t st2 = c.one(8000, kCmdRm | kAxisX | kAxisZ, d, 4);
  EXPECT_FALSE(st2 & kStatusError);
  EXPECT_EQ(status_data_bytes(st2), 2);
}

TEST(MlxEmul, QuantisationClippingAndUnsignedRes) {
  struct Case {
    uint8_t res;
    float b_ut;
    uint16_t expect;
  };
  // GAIN 7: the datasheet table 0.150 / 0.300 / 0.601 / 1.202 uT/LSB (A6); RES 2
  // centred on 0x8000, RES 3 on 0x4000, ranges +-22000 / +-11000 (A5).
  const Case cases[] = {
      {0, 10000.0f, 0x7FFF},              // 66667 counts: clipped
      {0, -10000.0f, 0x8000},
      {1, 3000.0f, 10000},                // 3000 / 0.300
      {2, 0.0f, 0x8000},
      {2, 6000.0f, 0x8000 + 9983},        // 6000 / 0.601 = 9983.4
      {2, -30000.0f, 0x8000 - 22000},     // -49917 counts: the RES 2 range ends at -22000
      {3, 12000.0f, 0x4000 + 9983},       // 12000 / 1.202
      {3, -1200.0f, 0x4000 - 998},        // -1200 / 1.202 = -998.3
      {3, 30000.0f, 0x4000 + 11000},      // 24958 counts: the RES 3 range ends at +11000
  };
  for (const Case& k : cases) {
    Chip c;
    c.setup(7, k.res);
    c.emul.set_field_ut(0, k.b_ut, 0.0f, 0.0f);
    c.one(0, kCmdSm | kAxisX);
    uint8_t d[2];
    c.one(5000, kCmdRm | kAxisX, d, 2);
    EXPECT_EQ(uword(d, 0), k.expect) << "res " << int(k.res) << " b " << k.b_ut;
  }
}

TEST(MlxEmul, EachAxisSeesItsOwnWindowMiddleInterpolated) {
  Chip c;
  c.setup(7, 0);  // setup traffic ends well before t = 1 ms
  // Ramps: 0 at t = 1 ms, +1000 uT (X) and -1000 uT (Y) at t = 11 ms.
  c.emul.set_field_ut(1000, 0.0f, 0.0f, 0.0f);
  c.emul.set_field_ut(11000, 1000.0f, -1000.0f, 0.0f);
  c.one(1000, kCmdSm | kAxisXY);  // the chip has the command 47.5 us in (start + 2 bytes)
  uint8_t d[4];
  c.one(6000, kCmdRm | kAxisXY, d, 4);
  // X window middle: 47.5 + 696 + 451/2 = 969 us after 1 ms -> 96.9 uT -> 646 LSB.
  // Y window middle: 969 + 451 = 1420 us -> -142.0 uT -> -946.67 -> -947 LSB.
  EXPECT_EQ(word(d, 0), 646);
  EXPECT_EQ(word(d, 1), -947);
}

class RampSource : public FieldSource {
 public:
  void field_at(uint64_t t_us, float* b3) override {
    b3[0] = 0.1f * static_cast<float>(t_us - 1000);
    b3[1] = -0.1f * static_cast<float>(t_us - 1000);
    b3[2] = 0.0f;
  }
};

TEST(MlxEmul, FieldSourceOverridesHistory) {
  Chip c;
  c.setup(7, 0);
  RampSource ramp;
  c.emul.set_field_ut(0, 5000.0f, 5000.0f, 0.0f);
  c.emul.set_field_source(&ramp);
  c.one(1000, kCmdSm | kAxisXY);
  uint8_t d[4];
  c.one(6000, kCmdRm | kAxisXY, d, 4);
  EXPECT_EQ(word(d, 0), 646);   // 96.9 uT at 969 us
  EXPECT_EQ(word(d, 1), -947);  // -142 uT at 1420 us
}

TEST(MlxEmul, NoiseIsSeededDeterministicAndHasTheRequestedRms) {
  auto run = [](uint64_t seed, std::vector<int>* out) {
    Chip c(seed);
    c.setup(7, 0);
    c.emul.set_noise_ut(3.0f);
    c.emul.set_field_ut(0, 1500.0f, 0.0f, 0.0f);
    for (int i = 0; i < 2000; ++i) {
      const uint64_t t = static_cast<uint64_t>(i) * 3000u;
      c.one(t, kCmdSm | kAxisX);
      uint8_t d[2];
      c.one(t + 2500, kCmdRm | kAxisX, d, 2);
      out->push_back(word(d, 0));
    }
  };
  std::vector<int> a, b, other;
  run(11, &a);
  run(11, &b);
  run(12, &other);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
  double sum = 0, sum2 = 0;
  for (int v : a) {
    const double ut = v * 0.150;
    sum += ut;
    sum2 += ut * ut;
  }
  const double mean = sum / a.size();
  const double rms = std::sqrt(sum2 / a.size() - mean * mean);
  EXPECT_NEAR(mean, 1500.0, 0.3);
  EXPECT_NEAR(rms, 3.0, 0.3);
}

TEST(MlxEmul, ResetRestoresNvDefaultsAndAbortsMeasurement) {
  Chip c;
  c.setup(3, 1);
  c.one(0, kCmdSm | kAxisXY);
  const uint8_t st = c.one(100, kCmdRt);
  EXPECT_TRUE(st & kStatusRs);  // the RT's own answer reports the reset
  uint16_t v = 0;
  EXPECT_FALSE(c.rr(3000, kRegConf0, &v) & kStatusRs);  // after the RT busy time (A2)
  EXPECT_EQ(v, kConf0Default);
  uint8_t d[4];
  EXPECT_TRUE(c.one(4000, kCmdRm | kAxisXY, d, 4) & kStatusError);  // nothing measured any more
}

TEST(MlxEmul, MemoryStoreAndRecall) {
  Chip c;
  c.setup(7, 0);
  c.wr(10, kRegConf0, conf0_word(2));
  c.one(20, kCmdHs);  // busy 15 ms storing (A2)
  c.wr(20000, kRegConf0, conf0_word(5));
  c.one(20040, kCmdHr);
  uint16_t v = 0;
  c.rr(20050, kRegConf0, &v);
  EXPECT_EQ(v, conf0_word(2));
  c.wr(20060, kRegConf0, conf0_word(5));
  c.one(20070, kCmdRt);
  c.rr(25000, kRegConf0, &v);
  EXPECT_EQ(v, conf0_word(2));  // RT loads RAM from NV
}

TEST(MlxEmul, UnknownCommandAckedWithError) {
  Chip c;
  c.setup(7, 0);
  const uint8_t st = c.one(10, 0x70);
  EXPECT_EQ(c.last, I2cStatus::kOk);
  EXPECT_TRUE(st & kStatusError);
  EXPECT_GE(c.emul.errors(), 1u);
  EXPECT_EQ(c.emul.command_count(0x70), 1u);
}

TEST(MlxEmul, BurstModeRejectsRegistersAndDeliversEachConversionOnce) {
  Chip c;
  c.setup(7, 0);
  c.emul.set_field_ut(0, 150.0f, 0.0f, 0.0f);
  const uint8_t st = c.one(1000, kCmdSb | kAxisXY);
  EXPECT_TRUE(st & kStatusBurst);
  uint16_t v = 0;
  EXPECT_TRUE(c.rr(1100, kRegConf0, &v) & kStatusError);
  uint8_t d[4];
  EXPECT_TRUE(c.one(2000, kCmdRm | kAxisXY, d, 4) & kStatusError);   // first not done
  EXPECT_FALSE(c.one(2800, kCmdRm | kAxisXY, d, 4) & kStatusError);  // done 1718 us after SB
  EXPECT_EQ(word(d, 0), 1000);
  EXPECT_TRUE(c.one(2900, kCmdRm | kAxisXY, d, 4) & kStatusError);   // same one again
  EXPECT_FALSE(c.one(4600, kCmdRm | kAxisXY, d, 4) & kStatusError);  // the next one
  EXPECT_FALSE(c.one(4700, kCmdEx) & kStatusBurst);
  EXPECT_FALSE(c.rr(4800, kRegConf0, &v) & kStatusError);
}

TEST(MlxEmul, UnplugNaksThenPowersUpFresh) {
  Chip c;
  c.setup(2, 0);
  apply_native_fault(c.bus, c.emul, static_cast<int>(EmulFault::kUnplug), true);
  c.one(10, kCmdNop);
  EXPECT_EQ(c.last, I2cStatus::kNak);
  apply_native_fault(c.bus, c.emul, static_cast<int>(EmulFault::kUnplug), false);
  uint16_t v = 0;
  const uint8_t st = c.rr(20, kRegConf0, &v);
  EXPECT_EQ(c.last, I2cStatus::kOk);
  EXPECT_FALSE(st & kStatusRs);  // a power-up leaves no RS (A3)
  EXPECT_EQ(v, kConf0Default);
}

TEST(MlxEmul, SensorResetIsOneShotGlitch) {
  Chip c;
  c.setup(2, 0);
  c.one(0, kCmdSm | kAxisXY);
  c.emul.set_fault(EmulFault::kSensorReset, true);
  const uint8_t st = c.one(100, kCmdNop);
  EXPECT_FALSE(st & kStatusRs);  // a glitch is not an RT: no RS (A3)
  EXPECT_FALSE(st & kStatusSm);  // idle after the glitch
  uint16_t v = 0;
  c.rr(200, kRegConf0, &v);
  EXPECT_EQ(v, kConf0Default);
  c.emul.set_fault(EmulFault::kSensorReset, false);
  EXPECT_FALSE(c.one(300, kCmdNop) & kStatusRs);
}

TEST(MlxEmul, StaleFreezesDataButAcks) {
  Chip c;
  c.setup(7, 0);
  c.emul.set_noise_ut(2.0f);
  c.emul.set_fault(EmulFault::kStale, true);
  uint8_t d1[4], d2[4];
  c.emul.set_field_ut(0, 100.0f, 200.0f, 0.0f);
  c.one(1000, kCmdSm | kAxisXY);
  EXPECT_FALSE(c.one(3000, kCmdRm | kAxisXY, d1, 4) & kStatusError);
  c.emul.set_field_ut(4000, 900.0f, -900.0f, 0.0f);
  c.one(4000, kCmdSm | kAxisXY);
  EXPECT_FALSE(c.one(6000, kCmdRm | kAxisXY, d2, 4) & kStatusError);
  EXPECT_EQ(word(d1, 0), word(d2, 0));
  EXPECT_EQ(word(d1, 1), word(d2, 1));
  c.emul.set_fault(EmulFault::kStale, false);
  c.one(7000, kCmdSm | kAxisXY);
  c.one(9000, kCmdRm | kAxisXY, d2, 4);
  EXPECT_NEAR(word(d2, 0), 6000, 40);  // 900 / 0.150, live again
}

TEST(MlxEmul, WrongIdIgnoresWritesAndAnswersGarbage) {
  Chip c;
  c.emul.set_fault(EmulFault::kWrongId, true);
  c.wr(0, 0x0A, 0x1234);
  uint16_t v = 0;
  c.rr(10, 0x0A, &v);
  EXPECT_NE(v, 0x1234);
  EXPECT_EQ(c.last, I2cStatus::kOk);
  c.emul.set_fault(EmulFault::kWrongId, false);
  c.wr(20, 0x0A, 0x1234);
  c.rr(30, 0x0A, &v);
  EXPECT_EQ(v, 0x1234);
}

TEST(MlxEmul, BusFaultsNakAndTimeoutWithBoundedBusTime) {
  Chip c;
  apply_native_fault(c.bus, c.emul, static_cast<int>(EmulFault::kNak), true);
  c.one(0, kCmdNop);
  EXPECT_EQ(c.last, I2cStatus::kNak);
  apply_native_fault(c.bus, c.emul, static_cast<int>(EmulFault::kNak), false);
  apply_native_fault(c.bus, c.emul, static_cast<int>(EmulFault::kStuckBus), true);
  const uint32_t cmds = c.emul.commands();
  c.one(1000, kCmdNop);
  EXPECT_EQ(c.last, I2cStatus::kTimeout);
  EXPECT_EQ(c.emul.commands(), cmds);  // nothing reached the chip
  // The timeout is bounded: the bus is free again within the transaction's length.
  EXPECT_LE(c.bus.bus_time_ns(), 1000u * 1000u + i2c_transfer_ns(1, 1));
  apply_native_fault(c.bus, c.emul, static_cast<int>(EmulFault::kStuckBus), false);
  c.one(2000, kCmdNop);
  EXPECT_EQ(c.last, I2cStatus::kOk);
  EXPECT_FALSE(apply_native_fault(c.bus, c.emul, 99, true));
}

TEST(MlxEmulBus, RoutingByAddressAndTiming) {
  I2cEmulBus bus(nullptr);
  Mlx90393Emul a, b;
  EXPECT_TRUE(bus.attach(0x0C, &a));
  EXPECT_TRUE(bus.attach(0x18, &b));
  EXPECT_FALSE(bus.attach(0x0C, &b));  // address taken
  uint8_t nop = kCmdNop, st = 0;
  EXPECT_EQ(bus.transfer(0x0D, &nop, 1, &st, 1), I2cStatus::kNak);
  bus.sync_us(100);
  EXPECT_EQ(bus.transfer(0x18, &nop, 1, &st, 1), I2cStatus::kOk);
  EXPECT_EQ(b.commands(), 1u);
  EXPECT_EQ(a.commands(), 0u);
  // Write phase start + addr + 1 byte + stop, read phase the same: 2 x 50 us.
  EXPECT_EQ(bus.bus_time_ns(), 100000u + 100000u);
  // A transaction issued "earlier" waits for the bus.
  bus.sync_us(150);
  bus.transfer(0x18, &nop, 1, &st, 1);
  EXPECT_EQ(bus.last_start_ns(), 200000u);
}

}  // namespace
}  // namespace meeso
