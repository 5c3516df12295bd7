// Acceptance tests through the whole firmware: the emulated MLX90393 sees a
// rotating dipole (tests/vdue_harness.h) with ~2 deg RMS angle noise; the
// firmware is calibrated from a few revolutions of raw samples
// (calibration_from_moments, zero_rad from the known geometry), then
//   - SQUARE / SINE output edges lie within 3 deg RMS of the commanded magnet
//     angle after lock, at 0.25 / 0.5 / 1 / 2 / 4 Hz;
//   - lock comes within 1.5 revolutions, and again after a frequency step;
//   - DELAY at exactly 1 Hz equals Eq. 13 within one tick (on the true field,
//     and with noise on the straight lines between the samples).
// Edge errors are measured against the true magnet angle at the tick edge
// where the DAC code changed. Figures are printed for the report.
#include <gtest/gtest.h>

#include <math.h>
#include <stdio.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "field_calibration.h"
#include "vdue_harness.h"

namespace {

using meeso_test::DipoleSource;
using meeso_test::Harness;
using meeso_test::wrap_pi_d;

const double kDeg = M_PI / 180.0;

struct Rig {
  explicit Rig(double f_hz, double noise_deg = 2.0, uint64_t seed = 3) : h(seed) {
    src.f_hz = f_hz;
    src.theta0 = 0.3;
    h.due.sensor().set_field_source(&src);
    h.due.sensor().set_noise_ut(static_cast<float>(src.noise_for_angle_deg(noise_deg)));
  }

  uint64_t now_us() const { return h.due.now_us(); }
  double revs_per_tick() const { return fabs(src.f_hz) * 1e-3; }

  // Moments over whole revolutions of the fresh samples, then the cal.* params.
  void calibrate(int revolutions = 2) {
    h.step(100);  // sensor init
    meeso::CalMoments m;
    const uint32_t ticks = static_cast<uint32_t>(lround(revolutions * 1000.0 / fabs(src.f_hz)));
    uint32_t seen = h.due.fw().samples();
    for (uint32_t i = 0; i < ticks; ++i) {
      h.step();
      if (h.due.fw().samples() != seen) {
        seen = h.due.fw().samples();
        m.add(h.due.fw().last_sample().bx_ut, h.due.fw().last_sample().by_ut);
      }
    }
    meeso::CalConfig cal = h.due.fw().config().cal;
    // The in-plane dipole field turns opposite to the magnet: mirror. With
    // B - c = k (2 cos th, -sin th) the mirrored whitening gives (cos th, sin th),
    // so the known geometry says zero_rad = 0.
    ASSERT_TRUE(meeso::calibration_from_moments(m, true, &cal));
    cal.zero_rad = 0.0f;
    const struct {
      const char* name;
      float v;
    } sets[] = {{"cal.offset_x_ut", cal.offset_x_ut}, {"cal.offset_y_ut", cal.offset_y_ut}, {"cal.w_xx", cal.w_xx},
                {"cal.w_xy", cal.w_xy},               {"cal.w_yx", cal.w_yx},               {"cal.w_yy", cal.w_yy},
                {"cal.zero_rad", cal.zero_rad}};
    for (const auto& s : sets) {
      char line[96];
      snprintf(line, sizeof line, "set %s %.9g", s.name, static_cast<double>(s.v));
      const std::string r = h.request(line);
      ASSERT_EQ(0u, r.find(std::string("ok set ") + s.name + "=")) << r;
    }
    h.step(1);  // the last change is adopted: tracking starts afresh here
    t_start_us = now_us();
  }

  // RMS angle error of n raw samples under the calibration in force: checks
  // that the rig really shows the ~2 deg of noise the acceptance asks for.
  double sample_noise_deg(int n) {
    double s2 = 0.0;
    int got = 0;
    uint32_t seen = h.due.fw().samples();
    while (got < n) {
      h.step();
      if (h.due.fw().samples() == seen) continue;
      seen = h.due.fw().samples();
      const meeso::FieldSample& fs = h.due.fw().last_sample();
      const double meas = meeso::field_angle_rad(h.due.fw().config().cal, fs.bx_ut, fs.by_ut);
      const double err = wrap_pi_d(meas - src.angle_at(fs.t_us));
      s2 += err * err;
      ++got;
    }
    return sqrt(s2 / n) / kDeg;
  }

  // Ticks until the tracker locks, at most max_ticks; -1 if it never does.
  long ticks_to_lock(long max_ticks) {
    for (long i = 0; i < max_ticks; ++i) {
      if (h.due.fw().lock() == meeso::LockState::kLocked) return i;
      h.step();
    }
    return -1;
  }

  // Runs n ticks and collects the angle error of every output edge. `low` is
  // the code-level test for "output low".
  struct Edges {
    std::vector<double> rising, falling;  // true angle at the edge minus commanded, rad
    double rms_deg() const {
      double s = 0.0;
      size_t n = 0;
      for (double e : rising) s += e * e, ++n;
      for (double e : falling) s += e * e, ++n;
      return n ? sqrt(s / n) / kDeg : 1e9;
    }
    size_t count() const { return rising.size() + falling.size(); }
  };
  Edges edges(uint32_t n, double rise_at_rad, double fall_at_rad, double threshold_v) {
    Edges e;
    bool was_high = h.due.v_out() > threshold_v;
    for (uint32_t i = 0; i < n; ++i) {
      h.step();
      const bool high = h.due.v_out() > threshold_v;
      if (high != was_high) {
        const double th = src.angle_at(now_us());
        (high ? e.rising : e.falling).push_back(wrap_pi_d(th - (high ? rise_at_rad : fall_at_rad)));
      }
      was_high = high;
    }
    return e;
  }

  Harness h;
  DipoleSource src;
  uint64_t t_start_us = 0;
};

const double kRates[] = {0.25, 0.5, 1.0, 2.0, 4.0};

TEST(SystemPhase, SquareEdgesWithin3DegRmsAndLockWithinOneAndAHalfTurns) {
  for (double f : kRates) {
    SCOPED_TRACE(testing::Message() << f << " Hz");
    Rig r(f);
    r.calibrate();
    ASSERT_EQ("ok square amplitude_v=3 phase_deg=270 duty=0.5", r.h.request("square amplitude_v=3 phase_deg=270"));
    const long lock = r.ticks_to_lock(static_cast<long>(3.0 / r.revs_per_tick()));
    ASSERT_GE(lock, 0) << "never locked";
    const double lock_revs = (r.now_us() - r.t_start_us) * 1e-6 * f;
    EXPECT_LE(lock_revs, 1.5);
    r.h.step(static_cast<uint32_t>(0.25 / r.revs_per_tick()));  // settle a quarter turn after lock
    // phi = 270 deg: high while frac((th + phi) / 2pi) < 0.5, i.e. rising at th = -phi.
    const double phi = 270.0 * kDeg;
    const Rig::Edges e = r.edges(static_cast<uint32_t>(4.0 / r.revs_per_tick()), -phi, M_PI - phi, 1.5);
    EXPECT_GE(e.count(), 7u);
    EXPECT_LE(e.rms_deg(), 3.0);
    const double noise = r.sample_noise_deg(400);  // the acceptance's ~2 deg, as the firmware saw it
    EXPECT_GT(noise, 1.5);
    EXPECT_LT(noise, 2.6);
    printf("[figures] square %.2f Hz: sample noise %.2f deg RMS, lock %.2f rev, %zu edges, edge error %.2f deg RMS\n",
           f, noise, lock_revs, e.count(), e.rms_deg());
  }
}

TEST(SystemPhase, SineZeroCrossingsWithin3DegRms) {
  for (double f : kRates) {
    SCOPED_TRACE(testing::Message() << f << " Hz");
    Rig r(f, 2.0, 17);
    r.calibrate();
    ASSERT_EQ("ok sine amplitude_v=3 phase_deg=45 offset_v=0", r.h.request("sine amplitude_v=3 phase_deg=45"));
    const long lock = r.ticks_to_lock(static_cast<long>(3.0 / r.revs_per_tick()));
    ASSERT_GE(lock, 0) << "never locked";
    const double lock_revs = (r.now_us() - r.t_start_us) * 1e-6 * f;
    EXPECT_LE(lock_revs, 1.5);
    r.h.step(static_cast<uint32_t>(0.25 / r.revs_per_tick()));
    // 3 sin(th + phi) crosses zero upwards at th = -phi, downwards at pi - phi.
    const double phi = 45.0 * kDeg;
    const Rig::Edges e = r.edges(static_cast<uint32_t>(4.0 / r.revs_per_tick()), -phi, M_PI - phi, 0.0);
    EXPECT_GE(e.count(), 7u);
    EXPECT_LE(e.rms_deg(), 3.0);
    printf("[figures] sine %.2f Hz: lock after %.2f rev, %zu crossings, error %.2f deg RMS\n", f, lock_revs,
           e.count(), e.rms_deg());
  }
}

TEST(SystemPhase, RelocksAfterAFrequencyStep) {
  const double steps[][2] = {{1.0, 2.0}, {2.0, 0.5}};
  for (const auto& s : steps) {
    SCOPED_TRACE(testing::Message() << s[0] << " -> " << s[1] << " Hz");
    Rig r(s[0]);
    r.calibrate();
    ASSERT_TRUE(r.h.request("square").find("ok square") == 0);
    ASSERT_GE(r.ticks_to_lock(4000), 0);
    r.h.step(1000);
    r.src.t_step_us = r.now_us() + 1;  // phase-continuous step
    r.src.f2_hz = s[1];
    r.h.step(1);
    const uint32_t settle = static_cast<uint32_t>(lround(1.5 * 1000.0 / s[1]));
    bool lost = false;
    for (uint32_t i = 0; i < settle; ++i) {
      r.h.step();
      lost |= r.h.due.fw().lock() != meeso::LockState::kLocked;
    }
    EXPECT_EQ(meeso::LockState::kLocked, r.h.due.fw().lock()) << "locked again 1.5 turns after the step";
    EXPECT_NEAR(s[1], r.h.due.fw().freq_hz(), 0.05 * s[1]);  // one noisy instantaneous estimate
    const double phi = 270.0 * kDeg;
    const Rig::Edges e = r.edges(static_cast<uint32_t>(lround(3.0 * 1000.0 / s[1])), -phi, M_PI - phi, 1.5);
    EXPECT_GE(e.count(), 5u);
    EXPECT_LE(e.rms_deg(), 3.0);
    printf("[figures] step %.1f -> %.1f Hz: %s during the first 1.5 turns, then %.2f deg RMS over %zu edges\n", s[0],
           s[1], lost ? "lock dropped and regained" : "lock held", e.rms_deg(), e.count());
  }
}

// A new calibration moves theta (here cal.zero_rad by 1.5 rad): the tracker
// must start over rather than stay locked and slew, so that no locked tick
// drives SQUARE from an angle that belongs to the old calibration. Every locked
// tick after the change has theta within 10 deg of the magnet angle under the
// new calibration, and the lock is back within 1.5 turns.
TEST(SystemPhase, ACalibrationChangeRestartsTheLock) {
  Rig r(1.0);
  r.calibrate();
  ASSERT_TRUE(r.h.request("square").find("ok square") == 0);
  ASSERT_GE(r.ticks_to_lock(4000), 0);
  r.h.step(500);
  const double shift_rad = 1.5;
  char line[64];
  snprintf(line, sizeof line, "set cal.zero_rad %.6f", shift_rad);
  ASSERT_EQ(0u, r.h.request(line).find("ok set cal.zero_rad="));
  int locked_ticks = 0;
  double worst_locked_deg = 0.0;
  for (int i = 0; i < 1500; ++i) {
    r.h.step();
    if (r.h.due.fw().lock() != meeso::LockState::kLocked) continue;
    ++locked_ticks;
    const double err = wrap_pi_d(r.h.due.fw().theta_rad() - (r.src.angle_at(r.now_us()) + shift_rad));
    worst_locked_deg = std::max(worst_locked_deg, fabs(err) / kDeg);
  }
  printf("[figures] cal.zero_rad +%.1f rad while locked: %d locked ticks in the next 1.5 turns, worst theta "
         "error while locked %.1f deg\n",
         shift_rad, locked_ticks, worst_locked_deg);
  EXPECT_GT(locked_ticks, 0) << "not locked again within 1.5 turns";
  EXPECT_LE(worst_locked_deg, 10.0);
}

// The samples the firmware saw (moment, Y field), in order.
struct SampleLog {
  std::vector<double> t_ms, by_ut;
  void record(const meeso::FieldSample& s) {
    t_ms.push_back(static_cast<double>(s.t_us) * 1e-3);
    by_ut.push_back(s.by_ut);
  }
  // The straight line between the samples around t (ms).
  double at(double t) const {
    size_t j = 1;
    while (j + 1 < t_ms.size() && t_ms[j] < t) ++j;
    return by_ut[j - 1] + (by_ut[j] - by_ut[j - 1]) * (t - t_ms[j - 1]) / (t_ms[j] - t_ms[j - 1]);
  }
};

// Eq. 13 with the rig's ~2 deg of sensor noise: u = 3 V at a DAC edge when
// the Y field k ms before it was at or above its midpoint, the field between
// samples taken as the straight line between them (computed here from the
// samples the firmware saw), compared edge by edge. Noise makes the signal
// chatter across the midpoint; a mismatch is allowed only within one tick
// of a crossing of that reference.
TEST(SystemPhase, DelayAtOneHertzEqualsEquation13WithinOneTick) {
  Rig r(1.0);
  r.calibrate();
  const double mid = r.h.due.fw().config().cal.offset_y_ut;
  ASSERT_EQ("ok delay samples=250 amplitude_v=3", r.h.request("delay samples=250 amplitude_v=3"));
  r.h.step(2);  // adopted
  const int k = 250;
  SampleLog log;
  std::vector<double> edge_ms;  // the DAC edge that just happened (the clock after a step)
  std::vector<int> high;        // the DAC at the high level from that edge
  uint32_t seen = r.h.due.fw().samples();
  for (int j = 0; j < 3000; ++j) {
    r.h.step();
    if (r.h.due.fw().samples() != seen) {
      seen = r.h.due.fw().samples();
      log.record(r.h.due.fw().last_sample());
    }
    edge_ms.push_back(static_cast<double>(r.now_us()) * 1e-3);
    high.push_back(r.h.due.v_out() > 1.5 ? 1 : 0);
  }
  ASSERT_GE(log.t_ms.size(), 1400u);  // ~500 Hz
  int checked = 0, exact = 0, transitions = 0, ref_transitions = 0, prev_ref = -1;
  for (int m = k + 10; m < 3000; ++m) {
    const double tq = edge_ms[m] - k;
    const int ref = log.at(tq) >= mid ? 1 : 0;
    ref_transitions += prev_ref >= 0 && ref != prev_ref;
    prev_ref = ref;
    exact += high[m] == ref;
    if (high[m] != ref) {
      double lo = log.at(tq - 1.0), hi = lo;
      for (double d = -0.75; d <= 1.0; d += 0.25) {
        const double w = log.at(tq + d);
        lo = std::min(lo, w);
        hi = std::max(hi, w);
      }
      ASSERT_TRUE(lo < mid && hi >= mid) << "edge " << m << ": no reference crossing within one tick";
    }
    transitions += high[m] != high[m - 1];
    ++checked;
  }
  EXPECT_GE(transitions, 4);  // ~2 per turn over ~2.7 turns (plus any chatter near the midpoint)
  printf("[figures] delay k=250 @1 Hz, 2 deg noise: %d edges checked, %d exact, rest within one tick of a "
         "crossing; %d output / %d reference transitions\n",
         checked, exact, transitions, ref_transitions);
}

// Against the true field, noise-free: every DAC transition lies within one
// tick of Eq. 13 on the continuous By(t - k Ts) (at the calibrated midpoint),
// although each sample reaches the firmware 1-3 ms after its moment.
TEST(SystemPhase, DelayTransitionsFollowTheTrueFieldWithinOneTick) {
  Rig r(1.0, 0.0);
  r.calibrate();
  const float mid = r.h.due.fw().config().cal.offset_y_ut;
  ASSERT_EQ("ok delay samples=250 amplitude_v=3", r.h.request("delay samples=250"));
  r.h.step(400);
  std::vector<int> high, ref;
  for (int j = 0; j < 4000; ++j) {
    r.h.step();
    high.push_back(r.h.due.v_out() > 1.5 ? 1 : 0);
    float b[3];
    r.src.field_at(r.now_us() - 250000u, b);
    ref.push_back(b[1] >= mid ? 1 : 0);
  }
  std::vector<int> eo, er;
  for (int j = 1; j < 3990; ++j) {
    if (high[j] != high[j - 1]) eo.push_back(j);
    if (ref[j] != ref[j - 1]) er.push_back(j);
  }
  ASSERT_GE(er.size(), 7u);
  ASSERT_EQ(er.size(), eo.size());
  int worst = 0, hist[3] = {0, 0, 0}, sum = 0;
  for (size_t i = 0; i < er.size(); ++i) {
    const int e = eo[i] - er[i];
    sum += e;
    EXPECT_LE(abs(e), 1) << "reference edge at tick " << er[i] << (ref[er[i]] ? " (rising)" : " (falling)");
    worst = std::max(worst, abs(e));
    if (abs(e) <= 1) ++hist[e + 1];
  }
  // Nor systematically late: the held latest sample alone makes every edge +1 here.
  EXPECT_LE(abs(sum), static_cast<int>(er.size()) / 2) << "sum of edge errors " << sum;
  printf("[figures] delay vs true field: %zu transitions, error -1/0/+1 tick: %d/%d/%d, worst %d tick(s)\n",
         er.size(), hist[0], hist[1], hist[2], worst);
}

}  // namespace

namespace {

// phase.latency_ms predicts theta further ahead, so every edge comes that
// much earlier: at 1 Hz, 10 ms = 3.6 deg before the commanded angle.
TEST(SystemPhase, LatencyCompensationMovesEdgesEarlier) {
  Rig r(1.0, 2.0, 23);
  r.calibrate();
  ASSERT_EQ("ok set phase.latency_ms=10", r.h.request("set phase.latency_ms 10"));
  ASSERT_TRUE(r.h.request("square").find("ok square") == 0);
  ASSERT_GE(r.ticks_to_lock(3000), 0);
  r.h.step(500);
  const double phi = 270.0 * kDeg;
  const Rig::Edges e = r.edges(6000, -phi, M_PI - phi, 1.5);
  double mean = 0.0;
  for (double x : e.rising) mean += x;
  for (double x : e.falling) mean += x;
  mean = mean / static_cast<double>(e.count()) / kDeg;
  EXPECT_GE(e.count(), 10u);
  EXPECT_NEAR(-3.6, mean, 1.0);
  printf("[figures] latency 10 ms @1 Hz: mean edge offset %.2f deg (expected -3.6)\n", mean);
}

}  // namespace
