// Voltage laws against the paper's equations, evaluated independently here
// (libm, double) from the same inputs.
#include <gtest/gtest.h>

#pragma GCC diagnostic ignored "-Wdouble-promotion"

#include <cmath>
#include <cstdint>
#include <deque>
#include <vector>

#include "config.h"
#include "voltage_laws.h"

namespace meeso {
namespace {

Config base_config(Mode m) {
  Config c = {};
  c.mode = m;
  c.law.dc_voltage_v = 1.25f;
  c.law.sine_amplitude_v = 2.5f;
  c.law.sine_phase_deg = 30.0f;
  c.law.sine_offset_v = 0.25f;
  c.law.square_amplitude_v = 3.0f;
  c.law.square_phase_deg = 270.0f;
  c.law.square_duty = 0.5f;
  c.law.delay_samples = 250;
  c.law.delay_amplitude_v = 3.0f;
  c.law.delay_axis = 1;
  c.law.delay_invert = 0;
  c.cal.offset_x_ut = -12.0f;
  c.cal.offset_y_ut = 40.0f;
  return c;
}

LawInputs locked_at(float theta) {
  LawInputs in;
  in.theta_rad = theta;
  in.locked = true;
  in.have_sample = true;
  in.axis_field_ut = 0.0f;
  return in;
}

int sign12(double x) { return x >= 0.0 ? 1 : -1; }  // Eq. 12

TEST(VoltageLaws, OffIsZeroAndDcIsTheSetting) {
  VoltageLaws laws;
  Config c = base_config(Mode::kOff);
  EXPECT_EQ(laws.evaluate(c, locked_at(1.0f)), 0.0f);
  c.mode = Mode::kDc;
  EXPECT_EQ(laws.evaluate(c, locked_at(1.0f)), 1.25f);
  LawInputs in = locked_at(1.0f);
  in.locked = false;
  in.have_sample = false;
  EXPECT_EQ(laws.evaluate(c, in), 1.25f);  // DC needs no sensor
  c.law.dc_voltage_v = -3.0f;
  EXPECT_EQ(laws.evaluate(c, in), -3.0f);
}

TEST(VoltageLaws, SineIsEq10OnTheAngle) {
  VoltageLaws laws;
  Config c = base_config(Mode::kSine);
  double worst = 0;
  for (int i = 0; i < 3600; ++i) {
    float th = static_cast<float>(2 * M_PI * i / 3600.0);
    double ref = 2.5 * std::sin(th + 30.0 * M_PI / 180.0) + 0.25;
    worst = std::max(worst, std::fabs(laws.evaluate(c, locked_at(th)) - ref));
  }
  EXPECT_LT(worst, 2.5 * 1e-5);
  LawInputs in = locked_at(1.0f);
  in.locked = false;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);  // 0 V until locked, offset included
}

TEST(VoltageLaws, SquareAtHalfDutyIsEq11) {
  VoltageLaws laws;
  const float phases[] = {0.0f, 90.0f, 180.0f, 270.0f, -45.0f, 360.0f};
  for (float ph : phases) {
    Config c = base_config(Mode::kSquare);
    c.law.square_phase_deg = ph;
    for (int i = 0; i < 7200; ++i) {
      double th = 2 * M_PI * (i + 0.37) / 7200.0;
      double arg = th + ph * M_PI / 180.0;
      if (std::fabs(std::sin(arg)) < 1e-4) continue;  // the edges themselves: float vs double
      double ref = 1.5 * (sign12(std::sin(arg)) + 1);   // Eq. 11 with A = 3
      EXPECT_EQ(laws.evaluate(c, locked_at(static_cast<float>(th))), static_cast<float>(ref))
          << "phase " << ph << " theta " << th;
    }
  }
}

TEST(VoltageLaws, SquareAtZeroArgumentIsHighPerEq12) {
  VoltageLaws laws;
  Config c = base_config(Mode::kSquare);
  c.law.square_phase_deg = 0.0f;
  EXPECT_EQ(laws.evaluate(c, locked_at(0.0f)), 3.0f);  // sign(0) = +1
}

TEST(VoltageLaws, SquareDutyIsTheHighFractionOfATurn) {
  VoltageLaws laws;
  const float duties[] = {0.0f, 0.1f, 0.25f, 0.8f, 1.0f};
  for (float d : duties) {
    Config c = base_config(Mode::kSquare);
    c.law.square_phase_deg = 0.0f;
    c.law.square_duty = d;
    int high = 0;
    const int n = 10000;
    for (int i = 0; i < n; ++i) {
      float th = static_cast<float>(2 * M_PI * (i + 0.5) / n);
      float v = laws.evaluate(c, locked_at(th));
      EXPECT_TRUE(v == 0.0f || v == 3.0f);
      if (v == 3.0f) {
        ++high;
        EXPECT_LT((i + 0.5) / n, d + 1e-4);  // high only in the first `duty` of the turn
      }
    }
    EXPECT_NEAR(high / static_cast<double>(n), d, 2e-4) << d;
  }
  Config c = base_config(Mode::kSquare);
  LawInputs in = locked_at(1.0f);
  in.locked = false;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
}

TEST(BitDelayLine, MatchesAReferenceQueue) {
  BitDelayLine line;
  std::deque<bool> ref;
  uint64_t s = 0x1234567;
  for (int i = 0; i < 7000; ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    bool b = (s >> 41) & 1;
    line.push(b);
    ref.push_front(b);
    if (ref.size() > kDelayMaxSamples) ref.pop_back();
    const uint16_t ks[] = {1, 2, 7, 250, 1999, 2000};
    for (uint16_t k : ks) {
      if (ref.size() >= k) {
        ASSERT_TRUE(line.filled(k));
        ASSERT_EQ(line.delayed(k), ref[k - 1]) << i << " k " << k;
      } else {
        ASSERT_FALSE(line.filled(k));
        ASSERT_FALSE(line.delayed(k));
      }
    }
  }
  EXPECT_FALSE(line.filled(0));
  EXPECT_FALSE(line.filled(2001));
  line.reset();
  EXPECT_FALSE(line.filled(1));
}

// The paper's rig at exactly 1 Hz: the delay axis is a sinusoid, sampled by
// the sensor at 500 Hz and held between samples; Eq. 13 reads it k = 250 ms
// back and thresholds at the midpoint. Reference: Eq. 13 on the held signal,
// computed here from the signal definition.
TEST(VoltageLaws, DelayAtOneHertzIsEq13WithinOneTick) {
  Config c = base_config(Mode::kDelay);
  const double mid = c.cal.offset_y_ut, amp = 180.0, f = 1.0, ph = 0.4;
  auto signal = [&](double t_s) { return mid + amp * std::sin(2 * M_PI * f * t_s + ph); };
  auto held = [&](int64_t tick) {  // latest 500 Hz sample at this tick (samples on even ticks)
    int64_t ts = tick - (tick % 2);
    return signal(ts * 1e-3);
  };
  VoltageLaws laws;
  const int n = 5000, k = c.law.delay_samples;
  std::vector<float> out(n);
  std::vector<int> ref(n);
  for (int i = 0; i < n; ++i) {
    LawInputs in = locked_at(0.0f);
    in.axis_field_ut = static_cast<float>(held(i));
    out[i] = laws.evaluate(c, in);
    ref[i] = i < k ? -1 : static_cast<int>(1.5 * (sign12(held(i - k) - mid) + 1));
  }
  int mismatches = 0;
  for (int i = 0; i < n; ++i) {
    if (i < k) {
      EXPECT_EQ(out[i], 0.0f) << "delay line not yet full at tick " << i;
      continue;
    }
    if (out[i] == static_cast<float>(ref[i])) continue;
    ++mismatches;
    // Allowed only next to a reference transition.
    bool near_edge = (i > k && ref[i - 1] != ref[i]) || (i + 1 < n && ref[i + 1] != ref[i]);
    EXPECT_TRUE(near_edge) << "tick " << i;
  }
  EXPECT_LE(mismatches, 2 * (n / 500 + 1));
  // And the output is a 1 Hz square: 3 V for half of each turn.
  int high = 0;
  for (int i = 1000; i < 5000; ++i) high += out[i] == 3.0f;
  EXPECT_NEAR(high, 2000, 4);
}

TEST(VoltageLaws, DelayAxisInvertAmplitudeAndReset) {
  Config c = base_config(Mode::kDelay);
  c.law.delay_samples = 3;
  c.law.delay_amplitude_v = 2.0f;
  VoltageLaws laws;
  LawInputs in = locked_at(0.0f);
  // Axis Y, midpoint 40: 50 -> 1, 30 -> 0, exactly 40 -> 1 (sign(0) = +1).
  const float ys[] = {50, 30, 40, 30, 30, 50, 50};
  std::vector<float> v;
  for (float y : ys) {
    in.axis_field_ut = y;
    v.push_back(laws.evaluate(c, in));
  }
  EXPECT_EQ(v[0], 0.0f);
  EXPECT_EQ(v[1], 0.0f);
  EXPECT_EQ(v[2], 0.0f);
  EXPECT_EQ(v[3], 2.0f);  // ys[0] = 50
  EXPECT_EQ(v[4], 0.0f);  // ys[1] = 30
  EXPECT_EQ(v[5], 2.0f);  // ys[2] = 40, the midpoint
  EXPECT_EQ(v[6], 0.0f);  // ys[3] = 30

  c.law.delay_invert = 1;
  laws.reset();
  for (int i = 0; i < 3; ++i) {
    in.axis_field_ut = 50;
    EXPECT_EQ(laws.evaluate(c, in), 0.0f);  // reset emptied the line
  }
  in.axis_field_ut = 50;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);  // inverted high bit
  in.axis_field_ut = 30;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(laws.evaluate(c, in), 0.0f);  // still the 50s
  EXPECT_EQ(laws.evaluate(c, in), 2.0f);  // the first 30, three ticks back, inverted

  // Axis X thresholds at offset_x_ut (-12).
  c.law.delay_invert = 0;
  c.law.delay_axis = 0;
  c.law.delay_samples = 1;
  laws.reset();
  in.axis_field_ut = -11.0f;
  laws.evaluate(c, in);
  in.axis_field_ut = -13.0f;
  EXPECT_EQ(laws.evaluate(c, in), 2.0f);
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
}

TEST(VoltageLaws, DelayWaitsForSamplesAndRejectsBadK) {
  Config c = base_config(Mode::kDelay);
  c.law.delay_samples = 2;
  VoltageLaws laws;
  LawInputs in = locked_at(0.0f);
  in.have_sample = false;
  in.axis_field_ut = 100.0f;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  in.have_sample = true;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  EXPECT_EQ(laws.evaluate(c, in), 3.0f);
  c.law.delay_samples = 0;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  c.law.delay_samples = kDelayMaxSamples + 1;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  // Five pushes so far; k = 2000 needs 2000 before its first read.
  c.law.delay_samples = kDelayMaxSamples;
  for (int i = 0; i < kDelayMaxSamples - 5; ++i) EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  EXPECT_EQ(laws.evaluate(c, in), 3.0f);
}

}  // namespace
}  // namespace meeso
