// Output stage: calibration mapping, validation, and the hard 3 V clamp that
// nothing can raise. Volts of a code are recomputed here in double from the
// calibration points, independently of the stage's own float arithmetic.
#include <gtest/gtest.h>

#pragma GCC diagnostic ignored "-Wdouble-promotion"

#include <cmath>
#include <cstdint>
#include <limits>

#include "config.h"
#include "output_stage.h"

namespace meeso {
namespace {

OutputConfig cal(uint16_t ca, float va, uint16_t cb, float vb, float limit = 3.0f) {
  OutputConfig c;
  c.cal_code_a = ca;
  c.cal_volts_a = va;
  c.cal_code_b = cb;
  c.cal_volts_b = vb;
  c.limit_v = limit;
  return c;
}

double volts_ref(const OutputConfig& c, uint16_t code) {
  return c.cal_volts_a + (static_cast<double>(code) - c.cal_code_a) *
                             (static_cast<double>(c.cal_volts_b) - c.cal_volts_a) /
                             (static_cast<double>(c.cal_code_b) - c.cal_code_a);
}

const float kNan = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

TEST(OutputStage, DefaultCalibrationEndsAndZero) {
  OutputStage s;
  EXPECT_EQ(s.code_for(-3.0f, nullptr), 0);
  EXPECT_EQ(s.code_for(3.0f, nullptr), 4095);
  EXPECT_NEAR(s.volts_for(0), -3.0, 1e-6);
  EXPECT_NEAR(s.volts_for(4095), 3.0, 1e-6);
  // 0 V sits at code 2047.5; the nearest code is within half a step of 0 V.
  uint16_t z = s.zero_code();
  EXPECT_TRUE(z == 2047 || z == 2048);
  EXPECT_LE(std::fabs(s.volts_for(z)), 0.5 * 6.0 / 4095 + 1e-6);
  float applied = 99.0f;
  EXPECT_EQ(s.code_for(0.0f, &applied), z);
  EXPECT_EQ(applied, s.volts_for(z));
  // 1 V -> (1 + 3) / 6 * 4095 = 2730
  EXPECT_EQ(s.code_for(1.0f, nullptr), 2730);
}

TEST(OutputStage, OutOfRangeAndNonFiniteCommands) {
  OutputStage s;
  float v = 0.0f;
  EXPECT_EQ(s.code_for(10.0f, &v), 4095);
  EXPECT_LE(v, 3.0f);
  EXPECT_EQ(s.code_for(-1e30f, &v), 0);
  EXPECT_GE(v, -3.0f);
  EXPECT_EQ(s.code_for(kInf, nullptr), 4095);
  EXPECT_EQ(s.code_for(-kInf, nullptr), 0);
  EXPECT_EQ(s.code_for(kNan, &v), s.zero_code());
  EXPECT_LE(std::fabs(v), 0.001f);
}

TEST(OutputStage, SoftLimitBelowTheHardLimit) {
  OutputStage s;
  s.configure(cal(0, -3.0f, 4095, 3.0f, 1.0f));
  float v;
  uint16_t c = s.code_for(3.0f, &v);
  EXPECT_LE(volts_ref(cal(0, -3.0f, 4095, 3.0f), c), 1.0);
  EXPECT_GT(v, 0.998f);
  c = s.code_for(-3.0f, &v);
  EXPECT_GE(volts_ref(cal(0, -3.0f, 4095, 3.0f), c), -1.0);
  // A limit above 3 V is still 3 V.
  s.configure(cal(0, -3.0f, 4095, 3.0f, 7.0f));
  EXPECT_LE(s.limit_v(), 3.0f);
  // Limit 0: only the 0 V code.
  s.configure(cal(0, -3.0f, 4095, 3.0f, 0.0f));
  EXPECT_EQ(s.code_for(3.0f, nullptr), s.zero_code());
  EXPECT_EQ(s.code_for(-3.0f, nullptr), s.zero_code());
}

TEST(OutputStage, ValidationRejectsDegenerateCalibrations) {
  EXPECT_TRUE(OutputStage::calibration_valid(cal(0, -3.0f, 4095, 3.0f)));
  EXPECT_TRUE(OutputStage::calibration_valid(cal(4095, -3.0f, 0, 3.0f)));     // inverted
  EXPECT_TRUE(OutputStage::calibration_valid(cal(1000, -1.0f, 3000, 1.5f)));  // extrapolated
  EXPECT_FALSE(OutputStage::calibration_valid(cal(100, -3.0f, 100, 3.0f)));   // equal codes
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, 0.0f, 4095, 0.2f)));     // 0.05 mV/code
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, 0.0f, 10, 5.0f)));       // 0.5 V/code
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, 1.0f, 4095, 3.0f)));     // 0 V unreachable
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, -3.0f, 4096, 3.0f)));    // code range
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, kNan, 4095, 3.0f)));
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, -3.0f, 4095, kInf)));
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, -3.0f, 4095, 3.0f, kNan)));
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, -3.0f, 4095, 3.0f, -1.0f)));
  // Slope exactly at the documented 0.1 mV/code bound passes, just below fails.
  EXPECT_TRUE(OutputStage::calibration_valid(cal(0, -0.2f, 4000, 0.2f)));   // 0.1 mV/code
  EXPECT_FALSE(OutputStage::calibration_valid(cal(0, -0.19f, 4000, 0.19f)));
}

TEST(OutputStage, InvalidCalibrationFallsBackToDefault) {
  OutputStage s;
  s.configure(cal(100, -3.0f, 100, 3.0f));
  EXPECT_EQ(s.code_for(-3.0f, nullptr), 0);
  EXPECT_EQ(s.code_for(3.0f, nullptr), 4095);
}

TEST(OutputStage, InvertedCalibration) {
  OutputStage s;
  OutputConfig c = cal(0, 3.0f, 4095, -3.0f);
  s.configure(c);
  EXPECT_EQ(s.code_for(3.0f, nullptr), 0);
  EXPECT_EQ(s.code_for(-3.0f, nullptr), 4095);
  EXPECT_EQ(s.code_for(1.0f, nullptr), 1365);  // (3 - 1) / 6 * 4095
  EXPECT_NEAR(volts_ref(c, s.zero_code()), 0.0, 0.00075);
}

TEST(OutputStage, SteepCalibrationCannotExceed3V) {
  // A +-10 V chain: most codes are out of bounds.
  OutputConfig c = cal(0, -10.0f, 4095, 10.0f);
  OutputStage s;
  s.configure(c);
  // Codes with |V| <= 3: [ceil(7/20*4095), floor(13/20*4095)] = [1434, 2661].
  EXPECT_EQ(s.min_code(), 1434);
  EXPECT_EQ(s.max_code(), 2661);
  EXPECT_EQ(s.code_for(3.0f, nullptr), 2661);
  EXPECT_EQ(s.code_for(100.0f, nullptr), 2661);
  EXPECT_EQ(s.code_for(-3.0f, nullptr), 1434);
  EXPECT_LE(volts_ref(c, 2661), 3.0);
  EXPECT_GT(volts_ref(c, 2662), 3.0);
}

TEST(OutputStage, VoltsForIsTheInverseOfCodeFor) {
  OutputStage s;
  for (uint16_t code = 0; code <= 4095; ++code) {
    float v = s.volts_for(code);
    EXPECT_EQ(s.code_for(v, nullptr), code) << code;
  }
}

struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * (next() >> 11) * (1.0 / 9007199254740992.0); }
};

float random_volts(Rng& r) {
  switch (r.next() % 8) {
    case 0: return kNan;
    case 1: return (r.next() & 1) ? kInf : -kInf;
    case 2: return static_cast<float>(r.uniform(-1e30, 1e30));
    case 3: return static_cast<float>(r.uniform(-1e-30, 1e-30));
    case 4: return static_cast<float>(r.uniform(-100, 100));
    default: return static_cast<float>(r.uniform(-3.5, 3.5));
  }
}

TEST(OutputStage, RandomizedNeverExceedsTheLimit) {
  Rng r{2024};
  int configs = 0, commands = 0;
  double max_abs = 0;
  while (configs < 3000) {
    OutputConfig c = cal(static_cast<uint16_t>(r.next() % 4096), static_cast<float>(r.uniform(-20, 20)),
                         static_cast<uint16_t>(r.next() % 4096), static_cast<float>(r.uniform(-20, 20)),
                         static_cast<float>(r.uniform(-0.5, 5.0)));
    if (r.next() % 4 == 0) c.cal_volts_a = static_cast<float>(r.uniform(-0.01, 0.01));  // 0 V near a point
    if (!OutputStage::calibration_valid(c)) continue;
    ++configs;
    OutputStage s;
    s.configure(c);
    const double limit = std::min(3.0, static_cast<double>(c.limit_v));
    const double half_step = 0.5 * std::fabs(volts_ref(c, 1) - volts_ref(c, 0));
    for (int i = 0; i < 300; ++i) {
      float cmd = random_volts(r);
      float applied = 0;
      uint16_t code = s.code_for(cmd, &applied);
      ++commands;
      ASSERT_LE(code, 4095);
      double v = volts_ref(c, code);
      max_abs = std::max(max_abs, std::fabs(v));
      // Hard: never beyond 3 V. Soft: within the limit, or the 0 V code when
      // the limit is below half a step.
      ASSERT_LE(std::fabs(v), 3.0 + 1e-5) << "code " << code << " cmd " << cmd;
      ASSERT_LE(std::fabs(v), std::max(limit, half_step) + 1e-5) << "code " << code;
      ASSERT_NEAR(applied, v, 1e-3 + 1e-5 * std::fabs(v));
      // The volts the firmware reports for its code (v_cmd_v) are within the
      // limit exactly, not only within float noise of it.
      if (limit >= 2.0 * half_step) {
        ASSERT_LE(std::fabs(applied), static_cast<float>(limit)) << "code " << code << " cmd " << cmd;
      }
      if (std::isnan(cmd)) {
        ASSERT_EQ(code, s.zero_code());
      }
    }
    ASSERT_LE(std::fabs(volts_ref(c, s.zero_code())), half_step + 1e-5);
  }
  std::printf("randomized output stage: %d calibrations, %d commands, max |V| %.6f V\n", configs,
              commands, max_abs);
}

}  // namespace
}  // namespace meeso
