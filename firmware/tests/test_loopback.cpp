// The output read-back: the divider's inverse (expected values worked by hand
// from the resistor values, not from the code), the tick's block averaging,
// and the `loopback` command through a virtual Due whose native board models
// the output chain (native/loopback_emul.*), with its faults.
#include <gtest/gtest.h>

#include <math.h>
#include <stdlib.h>

#include <string>

#include "loopback.h"
#include "loopback_emul.h"
#include "meeso_native.h"
#include "vdue_harness.h"

namespace {

using meeso_test::Harness;

// By hand, for r_in = 100k, r_up = 24k, r_down = 30k, 3.3 V, 4096 counts:
// g_in : g_up : g_down = 1/100 : 1/24 : 1/30 = 0.01 : 0.041667 : 0.033333, sum 0.085
// k = 0.01 / 0.085 = 2/17 = 0.117647; V_mid = 3.3 * 0.041667 / 0.085 = 1.617647 V
// volts per code at the IPMC = 3.3 / 4096 / k = 0.0068481 V
const double kMidCode = 1.617647 * 4096.0 / 3.3;  // 2007.80
const double kVoltsPerCode = 3.3 / 4096.0 * 8.5;  // 1/k = 8.5

TEST(Loopback, DividerConstantsAreTheHandWorkedOnes) {
  EXPECT_NEAR(2.0 / 17.0, meeso::loopback_gain(), 1e-6);
  EXPECT_NEAR(1.617647, meeso::loopback_mid_v(), 1e-5);
  // +-3 V and +-12 V (amplifier rails) stay inside the 0..3.3 V input range.
  EXPECT_NEAR(1.970588, meeso::loopback_mid_v() + 3.0f * meeso::loopback_gain(), 1e-5);
  EXPECT_GT(meeso::loopback_mid_v() - 12.0f * meeso::loopback_gain(), 0.1f);
  EXPECT_LT(meeso::loopback_mid_v() + 12.0f * meeso::loopback_gain(), 3.2f);
}

TEST(Loopback, CodeToVoltsIsTheDividersInverse) {
  EXPECT_NEAR(0.0, meeso::loopback_volts_for_code(static_cast<float>(kMidCode)), 5e-4);
  EXPECT_NEAR(100 * kVoltsPerCode, meeso::loopback_volts_for_code(static_cast<float>(kMidCode + 100)), 5e-4);
  EXPECT_NEAR(-438.1 * kVoltsPerCode, meeso::loopback_volts_for_code(static_cast<float>(kMidCode - 438.1)), 5e-4);
  // +3 V at the IPMC: node 1.970588 V = code 2445.99
  EXPECT_NEAR(3.0, meeso::loopback_volts_for_code(2445.99f), 1e-3);
}

TEST(Loopback, MeterPublishesWholeBlocksOnly) {
  meeso::LoopbackMeter m;
  meeso::LoopbackBlock b;
  EXPECT_FALSE(m.latest(&b));
  for (uint32_t t = 0; t < meeso::kLoopbackBlockTicks - 1; ++t) m.on_tick(1000, t);
  EXPECT_FALSE(m.latest(&b)) << "a block is published only when it is full";
  m.on_tick(1064, 63);
  ASSERT_TRUE(m.latest(&b));
  EXPECT_EQ(64u, b.count);
  EXPECT_EQ(63u * 1000u + 1064u, b.sum_codes);
  EXPECT_EQ(63u, b.end_tick);
  // A missing reading restarts the block: the next one holds only valid codes.
  for (uint32_t t = 64; t < 100; ++t) m.on_tick(2000, t);
  m.on_tick(meeso::kNoLoopbackCode, 100);
  m.on_tick(4096, 101);  // not a 12-bit code: also refused
  for (uint32_t t = 102; t < 102 + 63; ++t) m.on_tick(3000, t);
  ASSERT_TRUE(m.latest(&b));
  EXPECT_EQ(63u, b.end_tick) << "still the old block";
  m.on_tick(3000, 165);
  ASSERT_TRUE(m.latest(&b));
  EXPECT_EQ(165u, b.end_tick);
  EXPECT_EQ(64u * 3000u, b.sum_codes);
}

struct Reading {
  double volts;
  double code;
  unsigned n;
  unsigned tick;
};

Reading parse(const std::string& r) {
  Reading x = {0, 0, 0, 0};
  const char* p = strstr(r.c_str(), "volts=");
  if (p) x.volts = atof(p + 6);
  p = strstr(r.c_str(), "code=");
  if (p) x.code = atof(p + 5);
  p = strstr(r.c_str(), "n=");
  if (p) x.n = static_cast<unsigned>(atoi(p + 2));
  p = strstr(r.c_str(), "tick=");
  if (p) x.tick = static_cast<unsigned>(atoi(p + 5));
  return x;
}

TEST(Loopback, CommandReportsTheModelledOutput) {
  Harness h;
  EXPECT_EQ("ok loopback n=0", h.request("loopback")) << "no block before 64 ticks";
  h.step(200);
  Reading off = parse(h.request("loopback"));
  EXPECT_EQ(64u, off.n);
  EXPECT_NEAR(0.0, off.volts, 0.005) << "amplifier off: nothing on the terminals";
  EXPECT_NEAR(kMidCode, off.code, 0.5);
  for (double v : {2.0, -3.0, 0.5}) {
    char cmd[32];
    snprintf(cmd, sizeof cmd, "dc %g", v);
    ASSERT_EQ(0, h.request(cmd).compare(0, 6, "ok dc ")) << cmd;
    h.step(140);  // two whole blocks after the edge
    Reading r = parse(h.request("loopback"));
    EXPECT_EQ(64u, r.n);
    EXPECT_GE(r.tick, h.due.fw().ticks() - 64u);
    // Model truth and the reading agree within the ADC's noise and rounding.
    EXPECT_NEAR(h.due.ipmc_volts(), r.volts, 0.004) << cmd;
    EXPECT_NEAR(v, r.volts, v == -3.0 ? 0.006 : 0.004) << cmd;  // -3 V: the clamp rounds inward
  }
}

TEST(Loopback, FaultsChangeWhatTheReadBackSeesNotTheOutput) {
  Harness h;
  h.step(50);
  ASSERT_EQ("ok dc voltage_v=2", h.request("dc 2"));
  h.step(140);
  const uint16_t code = h.due.dac_code();
  ASSERT_TRUE(h.due.board().loopback().set_fault(MEESO_FAULT_AMP_GAIN, true));
  h.step(140);
  EXPECT_NEAR(2.2, parse(h.request("loopback")).volts, 0.005);
  EXPECT_EQ(code, h.due.dac_code()) << "the firmware's output is unchanged";
  h.due.board().loopback().set_fault(MEESO_FAULT_AMP_GAIN, false);
  h.due.board().loopback().set_fault(MEESO_FAULT_AMP_OFFSET, true);
  h.step(140);
  EXPECT_NEAR(2.15, parse(h.request("loopback")).volts, 0.005);
  h.due.board().loopback().set_fault(MEESO_FAULT_AMP_OFFSET, false);
  h.due.board().loopback().set_fault(MEESO_FAULT_LOOP_OPEN, true);
  h.step(140);
  EXPECT_NEAR(0.0, parse(h.request("loopback")).volts, 0.005) << "open wire: the bias, read as 0 V";
  EXPECT_FALSE(h.due.board().loopback().set_fault(MEESO_FAULT_NAK, true)) << "sensor faults go elsewhere";
}

TEST(Loopback, ArgumentsAreRefusedAndChangeNothing) {
  Harness h;
  h.step(100);
  ASSERT_EQ("ok dc voltage_v=1", h.request("dc 1"));
  h.step(5);
  const uint16_t code = h.due.dac_code();
  const std::string r = h.request("loopback 3");
  EXPECT_EQ(0, r.compare(0, 11, "err 2 E_ARG")) << r;
  h.step(5);
  EXPECT_EQ(code, h.due.dac_code());
  EXPECT_EQ(meeso::Mode::kDc, h.due.fw().config().mode);
  EXPECT_NE(std::string::npos, h.request("help").find(" loopback "));
}

TEST(LoopbackEmul, NoiseIsAboutOneLsbAndUnbiased) {
  meeso::LoopbackEmul e(3);
  e.set_output(4095, true);  // +3 V
  double sum = 0, sum2 = 0;
  const int n = 20000;
  const double expect = (1.617647 + 3.0 * 2.0 / 17.0) * 4096.0 / 3.3;  // 2445.99
  for (int i = 0; i < n; ++i) {
    const double c = e.read_code() - expect;
    sum += c;
    sum2 += c * c;
  }
  EXPECT_NEAR(0.0, sum / n, 0.05);
  // 1 LSB noise plus rounding (1/12 LSB^2): RMS sqrt(1 + 1/12) = 1.04
  EXPECT_NEAR(1.04, sqrt(sum2 / n), 0.05);
}

}  // namespace
