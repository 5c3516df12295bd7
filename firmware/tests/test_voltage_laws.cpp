// Voltage laws against the paper's equations, evaluated independently here
// (libm, double) from the same inputs.
#include <gtest/gtest.h>

#pragma GCC diagnostic ignored "-Wdouble-promotion"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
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
  in.sample_fresh = false;
  in.sample_t_us = 0;
  in.now_us = 0;
  in.sample_xy_us = 1718;  // X+Y SM time at OSR 0 / DIG_FILT 2 (datasheet formula, mlx90393_driver.h)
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
// the sensor at 500 Hz (samples stand for the even ticks and arrive at once);
// Eq. 13 reads it k = 250 ms before each DAC edge and thresholds at the
// midpoint. Reference: Eq. 13 on the continuous signal, computed here.
TEST(VoltageLaws, DelayAtOneHertzIsEq13WithinOneTick) {
  Config c = base_config(Mode::kDelay);
  const double mid = c.cal.offset_y_ut, amp = 180.0, f = 1.0, ph = 0.4;
  auto signal = [&](double t_s) { return mid + amp * std::sin(2 * M_PI * f * t_s + ph); };
  VoltageLaws laws;
  const int n = 5000, k = c.law.delay_samples;
  std::vector<float> out(n);
  std::vector<int> ref(n);
  LawInputs in = locked_at(0.0f);
  for (int i = 0; i < n; ++i) {
    in.now_us = static_cast<uint32_t>(i) * 1000u;
    in.sample_fresh = i % 2 == 0;
    if (in.sample_fresh) {
      in.sample_t_us = in.now_us;
      in.axis_field_ut = static_cast<float>(signal(i * 1e-3));
    }
    out[i] = laws.evaluate(c, in);
    // The code of tick i goes out at edge i + 1 and reads b at (i + 1 - k) ms.
    ref[i] = i < k - 1 ? -1 : static_cast<int>(1.5 * (sign12(signal((i + 1 - k) * 1e-3) - mid) + 1));
  }
  int mismatches = 0;
  for (int i = 0; i < n; ++i) {
    if (i < k - 1) {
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

// The sensor as the firmware sees it: a continuous field b(t), sampled every
// period_us (t_us = the moment a sample stands for), each sample delivered to
// the core at the first tick at least delay_us later, delay_us drawn in
// [min_delay_us, max_delay_us], in order and at most one per tick, as the
// driver reads them. Ticks are 1 ms apart from t0_us (near the 32-bit wrap:
// the law sees the low 32 bits of the clock).
struct SensorFeed {
  double mid_ut = 40.0, amp_ut = 180.0, f_hz = 1.0, ph_rad = 0.4;
  uint64_t t0_us = 4294967296ull - 700000ull;
  uint32_t period_us = 2000, first_sample_us = 437;
  uint32_t min_delay_us = 1000, max_delay_us = 3000;
  uint64_t seed = 77;
  double field(uint64_t t_us) const {  // b at an absolute time
    const double t = (static_cast<double>(t_us) - static_cast<double>(t0_us)) * 1e-6;
    return mid_ut + amp_ut * std::sin(2 * M_PI * f_hz * t + ph_rad);
  }
};

// Runs n ticks; out[i] is the law's value for the edge after tick i, ref[i]
// Eq. 13 on the continuous field at that edge: A when b(edge - k ms) >= mid.
void run_feed(const Config& c, const SensorFeed& f, int n, std::vector<float>* out, std::vector<int>* ref) {
  VoltageLaws laws;
  uint64_t s = f.seed;
  uint64_t next_t = f.t0_us + f.first_sample_us;  // next sample's moment
  uint64_t next_deliver = 0;
  bool have_next = false;
  LawInputs in = locked_at(0.0f);
  in.have_sample = false;
  const int k = c.law.delay_samples;
  for (int i = 0; i < n; ++i) {
    const uint64_t now = f.t0_us + static_cast<uint64_t>(i) * 1000u;
    if (!have_next) {
      s = s * 6364136223846793005ull + 1442695040888963407ull;
      const uint32_t d = f.min_delay_us + static_cast<uint32_t>((s >> 33) % (f.max_delay_us - f.min_delay_us + 1));
      next_deliver = std::max(next_t + d, next_deliver + 1000u);
      have_next = true;
    }
    in.sample_fresh = false;
    if (next_deliver <= now) {
      in.have_sample = true;
      in.sample_fresh = true;
      in.axis_field_ut = static_cast<float>(f.field(next_t));
      in.sample_t_us = static_cast<uint32_t>(next_t);
      next_t += f.period_us;
      have_next = false;
    }
    in.now_us = static_cast<uint32_t>(now);
    out->push_back(laws.evaluate(c, in));
    const uint64_t edge = now + 1000u;
    ref->push_back(f.field(edge - static_cast<uint64_t>(k) * 1000u) >= f.mid_ut ? 1 : 0);
  }
}

// Tick indices where the level changes, from tick `from` on, short of the
// last `tail` ticks (an edge there may have its partner past the end).
std::vector<int> transitions(const std::vector<int>& high, int from, int tail = 0) {
  std::vector<int> t;
  for (int i = from + 1; i < static_cast<int>(high.size()) - tail; ++i)
    if (high[i] != high[i - 1]) t.push_back(i);
  return t;
}

// Every DELAY edge within one tick of Eq. 13 on the true (continuous) field,
// at the sensor's ~500 Hz with 1-3 ms delivery delay, at several speeds, k and
// sample phases. The held latest sample alone puts edges 2-5 ticks late.
TEST(VoltageLaws, DelayEdgesWithinOneTickOfEq13OnTheTrueField) {
  struct Case {
    double f_hz;
    uint16_t k;
    uint32_t first_sample_us, period_us;
    double ph_rad;
  };
  const Case cases[] = {{1.0, 250, 437, 2000, 0.4},  {1.0, 250, 1999, 2000, 0.0}, {0.8, 100, 61, 2000, 2.1},
                        {3.0, 250, 900, 2100, 1.0},  {1.0, 2000, 10, 1900, 5.5},  {2.0, 10, 1500, 2000, 0.7}};
  int worst = 0, edges = 0, hist[3] = {0, 0, 0};
  for (const Case& cs : cases) {
    Config c = base_config(Mode::kDelay);
    c.law.delay_samples = cs.k;
    SensorFeed f;
    f.f_hz = cs.f_hz;
    f.first_sample_us = cs.first_sample_us;
    f.period_us = cs.period_us;
    f.ph_rad = cs.ph_rad;
    f.seed = 1000u + cs.k;
    const int n = cs.k + 6000;
    std::vector<float> out;
    std::vector<int> ref;
    run_feed(c, f, n, &out, &ref);
    std::vector<int> high;
    for (float v : out) {
      ASSERT_TRUE(v == 0.0f || v == 3.0f) << v;
      high.push_back(v == 3.0f ? 1 : 0);
    }
    const std::vector<int> eo = transitions(high, cs.k + 10, 10), er = transitions(ref, cs.k + 10, 10);
    ASSERT_GE(er.size(), 8u) << cs.f_hz;
    ASSERT_EQ(er.size(), eo.size()) << "f " << cs.f_hz << " k " << cs.k;
    for (size_t j = 0; j < er.size(); ++j) {
      const int e = eo[j] - er[j];
      EXPECT_LE(std::abs(e), 1) << "f " << cs.f_hz << " k " << cs.k << " reference edge at tick " << er[j];
      worst = std::max(worst, std::abs(e));
      if (std::abs(e) <= 1) ++hist[e + 1];
      ++edges;
    }
  }
  printf("[figures] delay edges vs Eq. 13 on the true field (500 Hz, 1-3 ms delivery): %d edges, "
         "error -1/0/+1 tick: %d/%d/%d, worst %d tick(s)\n",
         edges, hist[0], hist[1], hist[2], worst);
}

// A gap longer than a few sample periods is not interpolated across: the new
// level counts from the first sample after the gap (its own moment), not
// from a guess inside the gap.
TEST(VoltageLaws, DelayDoesNotInterpolateAcrossAGap) {
  Config c = base_config(Mode::kDelay);
  c.law.delay_samples = 50;
  VoltageLaws laws;
  LawInputs in = locked_at(0.0f);
  std::vector<int> high;
  // Below the midpoint (40) until t = 100 ms, then a 30 ms gap, then above.
  // Linear interpolation between (100 ms, 30) and (130 ms, 60) would say
  // 120 ms; the sample says only "by 130 ms".
  for (int i = 0; i < 400; ++i) {
    const uint32_t now = static_cast<uint32_t>(i) * 1000u;
    in.now_us = now;
    in.sample_fresh = false;
    if (i % 2 == 0 && (i <= 102 || i >= 132)) {
      in.sample_fresh = true;
      in.sample_t_us = now - 2000u;
      in.axis_field_ut = i <= 102 ? 30.0f : 60.0f;
    }
    high.push_back(laws.evaluate(c, in) == 3.0f ? 1 : 0);
  }
  // Sample at 130 ms: bits from tick 130 on are high; the edge after tick n
  // reads tick n + 1 - k: first high after tick 179.
  const std::vector<int> e = transitions(high, 60);
  ASSERT_EQ(1u, e.size());
  EXPECT_EQ(179, e[0]);

  // The same gap at 3 ms (under a few periods) is interpolated: samples at 100 ms
  // (30) and 103 ms (60) cross at 101 ms.
  laws.reset();
  high.clear();
  for (int i = 0; i < 300; ++i) {
    const uint32_t now = static_cast<uint32_t>(i) * 1000u;
    in.now_us = now;
    in.sample_fresh = false;
    if (i <= 102 ? i % 2 == 0 : (i - 105) % 2 == 0) {
      in.sample_fresh = true;
      in.sample_t_us = now - 2000u;
      in.axis_field_ut = i <= 102 ? 30.0f : 60.0f;
    }
    high.push_back(laws.evaluate(c, in) == 3.0f ? 1 : 0);
  }
  const std::vector<int> e2 = transitions(high, 60);
  ASSERT_EQ(1u, e2.size());
  EXPECT_EQ(150, e2[0]);  // tick 101's bit, read after tick 101 + k - 1
}

// Noise near the midpoint: every crossing is placed the same way, so the
// output is Eq. 13 on the straight lines between the samples (computed here
// from the samples), within one tick of each of its transitions.
TEST(VoltageLaws, DelayNoisyCrossingsFollowThePiecewiseLinearSignal) {
  Config c = base_config(Mode::kDelay);
  c.law.delay_samples = 40;
  const int k = c.law.delay_samples;
  const double mid = c.cal.offset_y_ut;
  VoltageLaws laws;
  LawInputs in = locked_at(0.0f);
  std::vector<double> st, sv;  // sample moments (ms) and values
  std::vector<int> high;
  uint64_t s = 99;
  for (int i = 0; i < 3000; ++i) {
    in.now_us = static_cast<uint32_t>(i) * 1000u;
    in.sample_fresh = false;
    if (i % 2 == 1 && i > 2) {
      s = s * 6364136223846793005ull + 1442695040888963407ull;
      const double noise = (static_cast<double>((s >> 40) % 2001) - 1000.0) * 0.02;  // +-20 uT
      const double t_ms = i - 2.3;
      in.sample_fresh = true;
      in.sample_t_us = static_cast<uint32_t>(t_ms * 1000.0 + 0.5);
      in.axis_field_ut = static_cast<float>(mid + 30.0 * std::sin(2 * M_PI * 2.0 * t_ms * 1e-3) + noise);
      st.push_back(in.sample_t_us * 1e-3);
      sv.push_back(in.axis_field_ut);
    }
    high.push_back(laws.evaluate(c, in) == 3.0f ? 1 : 0);
  }
  int mismatches = 0, ref_edges = 0, prev = -1;
  for (int i = k + 10; i < 2990; ++i) {
    const double tq = i + 1.0 - k;  // the moment the edge after tick i stands for, ms
    size_t j = 1;
    while (j + 1 < st.size() && st[j] < tq) ++j;
    const double v = sv[j - 1] + (sv[j] - sv[j - 1]) * (tq - st[j - 1]) / (st[j] - st[j - 1]);
    const int r = v >= mid ? 1 : 0;
    ref_edges += prev >= 0 && r != prev;
    if (high[i] != r) {
      ++mismatches;
      // Allowed only within one tick of a crossing of the reference.
      double lo = sv[0], hi = sv[0];
      for (int d = -1; d <= 1; ++d) {
        const double tt = tq + d;
        size_t m = 1;
        while (m + 1 < st.size() && st[m] < tt) ++m;
        const double w = sv[m - 1] + (sv[m] - sv[m - 1]) * (tt - st[m - 1]) / (st[m] - st[m - 1]);
        lo = d == -1 ? w : std::min(lo, w);
        hi = d == -1 ? w : std::max(hi, w);
      }
      EXPECT_TRUE(lo < mid && hi >= mid) << "tick " << i;
    }
    prev = r;
  }
  EXPECT_GE(ref_edges, 20);  // the noise does chatter across the midpoint
  printf("[figures] delay, noisy midpoint: %d reference transitions, %d ticks off (each within one tick)\n",
         ref_edges, mismatches);
}

// Without fresh samples the law holds the latest sample: each tick's bit is
// its level, and the edge after tick n reads tick n + 1 - k.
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
  EXPECT_EQ(v[2], 2.0f);  // ys[0] = 50, for the edge k = 3 ms after it
  EXPECT_EQ(v[3], 0.0f);  // ys[1] = 30
  EXPECT_EQ(v[4], 2.0f);  // ys[2] = 40, the midpoint
  EXPECT_EQ(v[5], 0.0f);  // ys[3] = 30
  EXPECT_EQ(v[6], 0.0f);  // ys[4] = 30

  c.law.delay_invert = 1;
  laws.reset();
  for (int i = 0; i < 2; ++i) {
    in.axis_field_ut = 50;
    EXPECT_EQ(laws.evaluate(c, in), 0.0f);  // reset emptied the line
  }
  in.axis_field_ut = 50;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);  // inverted high bit
  in.axis_field_ut = 30;
  for (int i = 0; i < 2; ++i) EXPECT_EQ(laws.evaluate(c, in), 0.0f);  // still the 50s
  EXPECT_EQ(laws.evaluate(c, in), 2.0f);  // the first 30, inverted

  // Axis X thresholds at offset_x_ut (-12): at offset_y_ut (40) both would be low.
  c.law.delay_invert = 0;
  c.law.delay_axis = 0;
  c.law.delay_samples = 1;
  laws.reset();
  in.axis_field_ut = -11.0f;
  EXPECT_EQ(laws.evaluate(c, in), 2.0f);
  in.axis_field_ut = -13.0f;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
}

// A change of delay.axis between two samples is not a crossing to place:
// the previous sample was of the other axis.
TEST(VoltageLaws, DelayDoesNotInterpolateAcrossAnAxisChange) {
  Config c = base_config(Mode::kDelay);
  c.law.delay_samples = 20;
  VoltageLaws laws;
  LawInputs in = locked_at(0.0f);
  std::vector<int> high;
  for (int i = 0; i < 100; ++i) {
    in.now_us = static_cast<uint32_t>(i) * 1000u;
    in.sample_fresh = i % 2 == 0;
    in.sample_t_us = in.now_us - 2000u;
    // Y axis (midpoint 40) at 100 uT, then from tick 40 the X axis (midpoint -12) at -1000 uT.
    if (i == 40) c.law.delay_axis = 0;
    in.axis_field_ut = c.law.delay_axis ? 100.0f : -1000.0f;
    high.push_back(laws.evaluate(c, in) == 3.0f ? 1 : 0);
  }
  // Low from tick 40's own bit on (interpolating 100 -> -1000 against one
  // midpoint would have moved it to tick 37): first low output after tick 59.
  const std::vector<int> e = transitions(high, 25);
  ASSERT_EQ(1u, e.size());
  EXPECT_EQ(59, e[0]);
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
  EXPECT_EQ(laws.evaluate(c, in), 3.0f);  // the first bit, for the edge k = 2 ms after it
  c.law.delay_samples = 0;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  c.law.delay_samples = kDelayMaxSamples + 1;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  // Four pushes so far; k = 2000 reads at the 2000th.
  c.law.delay_samples = kDelayMaxSamples;
  for (int i = 0; i < kDelayMaxSamples - 5; ++i) EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  EXPECT_EQ(laws.evaluate(c, in), 3.0f);
  // Samples stop (sensor lost): the line restarts, 0 V until k bits again.
  c.law.delay_samples = 2;
  in.have_sample = false;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  in.have_sample = true;
  EXPECT_EQ(laws.evaluate(c, in), 0.0f);
  EXPECT_EQ(laws.evaluate(c, in), 3.0f);
}

}  // namespace
}  // namespace meeso
