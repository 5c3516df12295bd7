// Phase tracker acceptance against a synthetic rig: a dipole magnet (Eq. 1 of
// the brief) turning at a constant rate, seen by a sensor at a fixed point,
// mapped through a calibration made from one noiseless revolution, 2 deg RMS
// angle noise (seeded PRNG), samples every 2 ms with exact mid-conversion
// timestamps delivered ~1 ms later, a 1 kHz tick that predicts the angle at the
// next DAC edge. Errors are measured against the true magnet angle.
#include <gtest/gtest.h>

#pragma GCC diagnostic ignored "-Wdouble-promotion"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "config.h"
#include "fastmath.h"
#include "field_calibration.h"
#include "phase_tracker.h"
#include "voltage_laws.h"

namespace meeso {
namespace {

struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return ((next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double gauss() {
    double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

double wrap_pi_d(double x) { return std::remainder(x, 2.0 * M_PI); }

// Dipole (moment 2 A m^2) turning in the x-z plane about the y axis; the
// sensor sits 60 mm below and 25 mm beside it, its X/Y axes rotated 30 deg
// from x/z and a background field added.
struct Rig {
  void field_ut(double theta, float* bx, float* by) const {
    const double rx = 0.025, rz = -0.060;
    double r = std::hypot(rx, rz), ux = rx / r, uz = rz / r;
    double mx = 2.0 * std::cos(theta), mz = 2.0 * std::sin(theta);
    double mdotu = mx * ux + mz * uz;
    double k = 1e-7 / (r * r * r) * 1e6;  // mu0/4pi / r^3, T -> uT
    double b_x = k * (3 * mdotu * ux - mx), b_z = k * (3 * mdotu * uz - mz);
    double a = 30.0 * M_PI / 180.0;
    *bx = static_cast<float>(std::cos(a) * b_x + std::sin(a) * b_z + 22.0);
    *by = static_cast<float>(-std::sin(a) * b_x + std::cos(a) * b_z - 41.0);
  }
  // The way the firmware is calibrated: moments over a revolution, the sense
  // from two nearby angles, zero_rad from a sample at a known angle.
  CalConfig calibrate() const {
    CalMoments m;
    for (int i = 0; i < 1000; ++i) {
      float bx, by;
      field_ut(2 * M_PI * i / 1000.0, &bx, &by);
      m.add(bx, by);
    }
    CalConfig cal = {};
    EXPECT_TRUE(calibration_from_moments(m, false, &cal));
    float b0x, b0y, b1x, b1y;
    field_ut(0.0, &b0x, &b0y);
    field_ut(0.05, &b1x, &b1y);
    double step = wrap_pi_d(field_angle_rad(cal, b1x, b1y) - field_angle_rad(cal, b0x, b0y));
    if (step < 0) {
      EXPECT_TRUE(calibration_from_moments(m, true, &cal));
    }
    cal.zero_rad = zero_rad_for(cal, b0x, b0y, 0.0f);
    return cal;
  }
};

struct Scenario {
  double f0_hz = 1.0;
  double f1_hz = 1.0;          // after t_step_s
  double t_step_s = 1e9;
  double theta0_rad = 0.7;
  double noise_deg = 2.0;
  double duration_s = 10.0;
  double stop_s = 1e9;         // samples stop here...
  double resume_s = 1e9;       // ...and resume here
  double garbage_from_s = 1e9; // measured angles become uniform noise
  int outlier_every = 0;       // every n-th sample after lock is off by ~180 deg (0 = none)
  uint32_t period_us = 2000;
  uint32_t deliver_us = 950;   // sample (mid-conversion) -> on_sample delay
  uint64_t t0_us = 5000000123ull;  // far from zero: 64-bit time paths
  double latency_ms = 0.0;
  uint64_t seed = 1;
};

struct TickRecord {
  double t_s;        // DAC edge time, seconds from start
  double err_rad;    // predicted - true angle at the edge
  LockState lock;
  float v_square;
  float v_sine;
  double true_theta;
  float freq_hz;
  float res_abs_rad;  // the tracker's smoothed |residual| after this tick's samples
};

double true_theta(const Scenario& s, double t) {
  if (t < s.t_step_s) return s.theta0_rad + 2 * M_PI * s.f0_hz * t;
  return s.theta0_rad + 2 * M_PI * s.f0_hz * s.t_step_s + 2 * M_PI * s.f1_hz * (t - s.t_step_s);
}

std::vector<TickRecord> run(const Scenario& s, PhaseTracker* tr_out = nullptr) {
  Rig rig;
  CalConfig cal = rig.calibrate();
  Config cfg = {};
  cfg.law.square_amplitude_v = 3.0f;
  cfg.law.square_phase_deg = 270.0f;
  cfg.law.square_duty = 0.5f;
  cfg.law.sine_amplitude_v = 3.0f;
  cfg.law.sine_phase_deg = 40.0f;
  cfg.law.sine_offset_v = 0.0f;
  Config cfg_sine = cfg;
  cfg.mode = Mode::kSquare;
  cfg_sine.mode = Mode::kSine;
  VoltageLaws sq, sn;
  PhaseTracker tr;
  Rng rng{s.seed};
  std::vector<TickRecord> out;
  const uint64_t n_ticks = static_cast<uint64_t>(s.duration_s * 1000.0);
  const uint64_t first_sample_us = s.t0_us + 437;  // not aligned with ticks
  uint64_t next_sample_us = first_sample_us;
  const uint64_t latency_us = static_cast<uint64_t>(s.latency_ms * 1000.0);
  uint64_t sample_no = 0;
  for (uint64_t k = 1; k <= n_ticks; ++k) {
    uint64_t now = s.t0_us + k * 1000;
    while (next_sample_us + s.deliver_us <= now) {
      double ts = (next_sample_us - s.t0_us) * 1e-6;
      next_sample_us += s.period_us;
      if (ts >= s.stop_s && ts < s.resume_s) continue;
      float meas;
      ++sample_no;
      if (s.outlier_every && ts > 1.0 && sample_no % s.outlier_every == 0) {
        float bx, by;
        rig.field_ut(true_theta(s, ts) + M_PI, &bx, &by);
        meas = field_angle_rad(cal, bx, by);
      } else if (ts >= s.garbage_from_s) {
        meas = static_cast<float>(2 * M_PI * rng.uniform());
      } else {
        float bx, by;
        rig.field_ut(true_theta(s, ts), &bx, &by);
        meas = field_angle_rad(cal, bx, by) +
               static_cast<float>(rng.gauss() * s.noise_deg * M_PI / 180.0);
      }
      tr.on_sample(meas, next_sample_us - s.period_us);
    }
    tr.on_tick(now);
    uint64_t edge = now + 1000;
    LawInputs in;
    in.theta_rad = tr.predict_rad(edge + latency_us);
    in.locked = tr.lock() == LockState::kLocked;
    in.have_sample = true;
    in.axis_field_ut = 0.0f;
    TickRecord r;
    r.t_s = (edge - s.t0_us) * 1e-6;
    r.true_theta = true_theta(s, r.t_s + s.latency_ms * 1e-3);
    r.err_rad = wrap_pi_d(in.theta_rad - r.true_theta);
    r.lock = tr.lock();
    r.v_square = sq.evaluate(cfg, in);
    r.v_sine = sn.evaluate(cfg_sine, in);
    r.freq_hz = tr.freq_hz();
    r.res_abs_rad = tr.mean_abs_residual_rad();
    out.push_back(r);
  }
  if (tr_out) *tr_out = tr;
  return out;
}

// Seconds from start until the tracker is locked and stays locked to `until_s`
// (negative if it never settles into lock).
double settled_lock_s(const std::vector<TickRecord>& rec, double from_s, double until_s) {
  double t_lock = -1;
  for (const TickRecord& r : rec) {
    if (r.t_s < from_s) continue;
    if (r.t_s > until_s) break;
    if (r.lock == LockState::kLocked) {
      if (t_lock < 0) t_lock = r.t_s;
    } else {
      t_lock = -1;
    }
  }
  return t_lock;
}

struct EdgeStats {
  int n = 0;
  double sum2 = 0, worst = 0;
  void add(double e) {
    ++n;
    sum2 += e * e;
    worst = std::max(worst, std::fabs(e));
  }
  double rms_deg() const { return n ? std::sqrt(sum2 / n) * 180.0 / M_PI : 0.0; }
  double worst_deg() const { return worst * 180.0 / M_PI; }
};

// Output edges of the square (duty 0.5, phi 270 deg) and sine (phi 40 deg,
// zero crossings) laws from from_s on, against the true magnet angle at the
// edge: the square switches where theta + phi crosses 0 or pi, the sine crosses
// zero there too.
void edge_errors(const std::vector<TickRecord>& rec, double from_s, EdgeStats* sq, EdgeStats* sn) {
  const double phi_sq = 270.0 * M_PI / 180.0, phi_sn = 40.0 * M_PI / 180.0;
  for (size_t i = 1; i < rec.size(); ++i) {
    const TickRecord &a = rec[i - 1], &b = rec[i];
    if (b.t_s < from_s || a.lock != LockState::kLocked || b.lock != LockState::kLocked) continue;
    if ((a.v_square > 1.5f) != (b.v_square > 1.5f)) {
      double x = b.true_theta + phi_sq;
      sq->add(std::min(std::fabs(wrap_pi_d(x)), std::fabs(wrap_pi_d(x - M_PI))));
    }
    if ((a.v_sine >= 0.0f) != (b.v_sine >= 0.0f)) {
      double x = b.true_theta + phi_sn;
      sn->add(std::min(std::fabs(wrap_pi_d(x)), std::fabs(wrap_pi_d(x - M_PI))));
    }
  }
}

double angle_rms_deg(const std::vector<TickRecord>& rec, double from_s) {
  double s2 = 0;
  int n = 0;
  for (const TickRecord& r : rec) {
    if (r.t_s < from_s || r.lock != LockState::kLocked) continue;
    s2 += r.err_rad * r.err_rad;
    ++n;
  }
  return n ? std::sqrt(s2 / n) * 180.0 / M_PI : 1e9;
}

class ConstantRate : public ::testing::TestWithParam<double> {};

TEST_P(ConstantRate, LocksWithinOneAndAHalfTurnsAndEdgesWithin3Deg) {
  const double f = GetParam();
  Scenario s;
  s.f0_hz = s.f1_hz = f;
  s.duration_s = std::max(4.0, 12.0 / std::fabs(f));
  s.seed = static_cast<uint64_t>(1000 + f * 100);
  PhaseTracker tr;
  std::vector<TickRecord> rec = run(s, &tr);
  double t_lock = settled_lock_s(rec, 0.0, s.duration_s);
  ASSERT_GT(t_lock, 0.0) << "never settled into lock";
  // At a constant rate the rate-change detector must stay quiet.
  EXPECT_EQ(tr.boosts(), 0u);
  double first_sample_s = 437e-6;
  double lock_revs = (t_lock - first_sample_s) * std::fabs(f);
  EdgeStats sq, sn;
  edge_errors(rec, t_lock, &sq, &sn);
  double ang = angle_rms_deg(rec, t_lock);
  float fest = rec.back().freq_hz;
  std::printf("f=%+5.2f Hz: lock after %.3f rev (%.0f ms); edges square %d rms %.2f max %.2f deg, "
              "sine %d rms %.2f max %.2f deg; angle rms %.2f deg; freq est %.4f Hz\n",
              f, lock_revs, t_lock * 1e3, sq.n, sq.rms_deg(), sq.worst_deg(), sn.n, sn.rms_deg(),
              sn.worst_deg(), ang, fest);
  EXPECT_LE(lock_revs, 1.5);
  ASSERT_GE(sq.n, 10);
  ASSERT_GE(sn.n, 10);
  EXPECT_LE(sq.rms_deg(), 3.0);
  EXPECT_LE(sn.rms_deg(), 3.0);
  EXPECT_LE(ang, 3.0);
  EXPECT_NEAR(fest, f, 0.01 * std::fabs(f) + 0.005);
}

// The same acceptance over many noise seeds and start angles: the worst case,
// not one lucky draw.
TEST(PhaseTracker, AcceptanceHoldsOverSeeds) {
  const double rates[] = {0.25, 0.5, 1.0, 2.0, 4.0};
  double worst_revs = 0, worst_sq = 0, worst_sn = 0;
  for (double f : rates) {
    for (int seed = 0; seed < 12; ++seed) {
      Scenario s;
      s.f0_hz = s.f1_hz = (seed & 1) ? -f : f;
      s.theta0_rad = 0.5 * seed;
      s.duration_s = std::max(3.0, 6.0 / f);
      s.seed = 9000 + static_cast<uint64_t>(seed) * 31 + static_cast<uint64_t>(f * 8);
      std::vector<TickRecord> rec = run(s);
      double t_lock = settled_lock_s(rec, 0.0, s.duration_s);
      ASSERT_GT(t_lock, 0.0) << f << " seed " << seed;
      EdgeStats sq, sn;
      edge_errors(rec, t_lock, &sq, &sn);
      worst_revs = std::max(worst_revs, (t_lock - 437e-6) * f);
      worst_sq = std::max(worst_sq, sq.rms_deg());
      worst_sn = std::max(worst_sn, sn.rms_deg());
    }
  }
  std::printf("over 60 runs: worst lock %.3f rev, worst edge rms square %.2f deg, sine %.2f deg\n",
              worst_revs, worst_sq, worst_sn);
  EXPECT_LE(worst_revs, 1.5);
  EXPECT_LE(worst_sq, 3.0);
  EXPECT_LE(worst_sn, 3.0);
}

INSTANTIATE_TEST_SUITE_P(PaperRates, ConstantRate,
                         ::testing::Values(0.25, 0.5, 1.0, 2.0, 4.0, -0.25, -1.0, -4.0));

struct StepCase {
  double f0, f1;
};
class FrequencyStep : public ::testing::TestWithParam<StepCase> {};

std::string hz_name(double f) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%s%dmHz", f < 0 ? "minus" : "", static_cast<int>(std::fabs(f) * 1000 + 0.5));
  return buf;
}
std::string step_name(const ::testing::TestParamInfo<StepCase>& info) {
  return hz_name(info.param.f0) + "_to_" + hz_name(info.param.f1);
}

TEST_P(FrequencyStep, RelocksWithinOneAndAHalfTurnsOfTheNewRate) {
  StepCase c = GetParam();
  Scenario s;
  s.f0_hz = c.f0;
  s.f1_hz = c.f1;
  s.t_step_s = 4.0 / std::fabs(c.f0) + 0.123;
  s.duration_s = s.t_step_s + 12.0 / std::fabs(c.f1);
  s.seed = 77;
  std::vector<TickRecord> rec = run(s);
  ASSERT_GT(settled_lock_s(rec, 0.0, s.t_step_s), 0.0) << "not locked before the step";
  // Locked from 1.5 turns of the new rate after the step until the end.
  double deadline = s.t_step_s + 1.5 / std::fabs(c.f1);
  double t_relock = settled_lock_s(rec, s.t_step_s, s.duration_s);
  bool dropped = false;
  double worst_transient = 0;
  for (const TickRecord& r : rec) {
    if (r.t_s < s.t_step_s) continue;
    if (r.lock != LockState::kLocked) dropped = true;
    if (r.t_s < deadline) worst_transient = std::max(worst_transient, std::fabs(r.err_rad));
  }
  EdgeStats sq, sn;
  edge_errors(rec, std::max(deadline, t_relock), &sq, &sn);
  std::printf("step %+.2f -> %+.2f Hz: lock %s, settled %.3f rev after the step, transient max %.1f deg; "
              "edges after: square rms %.2f deg (%d), sine rms %.2f deg (%d); freq est %.4f Hz\n",
              c.f0, c.f1, dropped ? "dropped" : "kept", (t_relock - s.t_step_s) * std::fabs(c.f1),
              worst_transient * 180 / M_PI, sq.rms_deg(), sq.n, sn.rms_deg(), sn.n, rec.back().freq_hz);
  ASSERT_GT(t_relock, 0.0);
  EXPECT_LE(t_relock, deadline);
  ASSERT_GE(sq.n, 10);
  EXPECT_LE(sq.rms_deg(), 3.0);
  EXPECT_LE(sn.rms_deg(), 3.0);
  // 1 % or the noise floor of the averaged rate (~0.003 Hz RMS at 2 deg).
  EXPECT_NEAR(rec.back().freq_hz, c.f1, 0.01 * std::fabs(c.f1) + 0.005);
}

INSTANTIATE_TEST_SUITE_P(Steps, FrequencyStep,
                         ::testing::Values(StepCase{1.0, 2.0}, StepCase{2.0, 0.5}, StepCase{0.25, 4.0},
                                           StepCase{4.0, 0.25}, StepCase{1.0, -1.0}),
                         step_name);

TEST(PhaseTracker, UnlocksWhenSamplesStopAndRelocksWhenTheyReturn) {
  Scenario s;
  s.f0_hz = s.f1_hz = 1.0;
  s.stop_s = 3.0;
  s.resume_s = 4.0;
  s.duration_s = 8.0;
  std::vector<TickRecord> rec = run(s);
  ASSERT_GT(settled_lock_s(rec, 0.0, s.stop_s), 0.0);
  // The last sample before the stop is at most one period before stop_s; the
  // lock must be gone kSampleTimeoutUs after it, plus a tick.
  double t_none = -1;
  for (const TickRecord& r : rec) {
    if (r.t_s > s.stop_s && r.lock == LockState::kNone) {
      t_none = r.t_s;
      break;
    }
  }
  ASSERT_GT(t_none, 0.0);
  EXPECT_LE(t_none - s.stop_s, PhaseTracker::kSampleTimeoutUs * 1e-6 + 0.003);
  for (const TickRecord& r : rec) {
    if (r.t_s > t_none && r.t_s < s.resume_s) {
      EXPECT_EQ(r.lock, LockState::kNone) << r.t_s;
    }
  }
  double relock = settled_lock_s(rec, s.resume_s, s.duration_s);
  ASSERT_GT(relock, 0.0);
  EXPECT_LE(relock - s.resume_s, 1.5);
  EdgeStats sq, sn;
  edge_errors(rec, relock, &sq, &sn);
  EXPECT_LE(sq.rms_deg(), 3.0);
}

TEST(PhaseTracker, UnlocksOnPersistentlyLargeResidual) {
  Scenario s;
  s.garbage_from_s = 3.0;
  s.duration_s = 6.0;
  std::vector<TickRecord> rec = run(s);
  ASSERT_GT(settled_lock_s(rec, 0.0, 3.0), 0.0);
  double t_unlock = -1;
  int locked_after = 0;
  for (const TickRecord& r : rec) {
    if (r.t_s < 3.0) continue;
    if (r.lock != LockState::kLocked && t_unlock < 0) t_unlock = r.t_s;
    if (r.t_s > 3.5 && r.lock == LockState::kLocked) ++locked_after;
  }
  ASSERT_GT(t_unlock, 0.0);
  std::printf("garbage angles: unlocked after %.0f ms; locked ticks later: %d\n", (t_unlock - 3.0) * 1e3,
              locked_after);
  EXPECT_LE(t_unlock - 3.0, 0.2);
  EXPECT_EQ(locked_after, 0);
}

TEST(PhaseTracker, LockedEstimateShrugsOffSingleOutliers) {
  Scenario s;
  s.f0_hz = s.f1_hz = 2.0;
  s.outlier_every = 97;  // one sample in 97 is half a turn off
  s.duration_s = 8.0;
  std::vector<TickRecord> rec = run(s);
  double t_lock = settled_lock_s(rec, 0.0, s.duration_s);
  ASSERT_GT(t_lock, 0.0);
  ASSERT_LT(t_lock, 1.0);  // locked before the outliers start
  double worst = 0;
  for (const TickRecord& r : rec)
    if (r.t_s > 1.0) worst = std::max(worst, std::fabs(r.err_rad));
  EdgeStats sq, sn;
  edge_errors(rec, 1.0, &sq, &sn);
  std::printf("outliers every 97 samples: worst angle error %.2f deg, square edge rms %.2f deg\n",
              worst * 180 / M_PI, sq.rms_deg());
  EXPECT_LT(worst * 180 / M_PI, 5.0);
  EXPECT_LE(sq.rms_deg(), 3.0);
}

// A slower sensor setting (higher OSR): 250 Hz samples. The gains are per
// sample, so lock takes twice as long in time; tracking stays within spec.
TEST(PhaseTracker, SlowerSampleRateStillTracks) {
  const double rates[] = {0.5, 1.0, 2.0};
  for (double f : rates) {
    Scenario s;
    s.f0_hz = s.f1_hz = f;
    s.period_us = 4000;
    s.deliver_us = 2100;
    s.duration_s = 10.0;
    std::vector<TickRecord> rec = run(s);
    double t_lock = settled_lock_s(rec, 0.0, s.duration_s);
    ASSERT_GT(t_lock, 0.0) << f;
    EdgeStats sq, sn;
    edge_errors(rec, t_lock, &sq, &sn);
    std::printf("250 Hz samples, f=%.1f Hz: lock %.3f rev, square edge rms %.2f deg\n", f, t_lock * f,
                sq.rms_deg());
    EXPECT_LE(t_lock * f, 1.5);
    EXPECT_LE(sq.rms_deg(), 3.0);
    EXPECT_NEAR(rec.back().freq_hz, f, 0.01 * f + 0.005);
  }
}

TEST(PhaseTracker, NeverLocksOnNoise) {
  Scenario s;
  s.garbage_from_s = 0.0;
  s.duration_s = 20.0;
  std::vector<TickRecord> rec = run(s);
  int locked = 0;
  for (const TickRecord& r : rec) locked += r.lock == LockState::kLocked;
  EXPECT_EQ(locked, 0);
}

// Lock hysteresis at high angle noise. Lock means SINE and SQUARE drive the
// IPMC from the predicted angle, so it must be earned with a small residual
// and kept through noise bursts: entering lock uses the strict threshold
// (mean |residual| 0.15 rad), leaving it the loose one (0.35 rad). At 20 deg
// RMS noise the mean |residual| sits between the two (~0.3 rad): a tracker
// that entered lock on the loose threshold would lock there and flap, driving
// the output from an angle tens of degrees off.
struct LockHistory {
  int locked_ticks = 0;
  int entries = 0;  // transitions into kLocked
  int exits = 0;    // transitions out of kLocked
  double first_lock_s = -1;
  double first_lock_res_rad = 0;  // tracker's mean |residual| at the first locked tick
  double first_lock_err_rad = 0;  // predicted - true angle there
  double worst_locked_err_rad = 0;
};

LockHistory lock_history(const std::vector<TickRecord>& rec) {
  LockHistory h;
  LockState prev = LockState::kNone;
  for (const TickRecord& r : rec) {
    const bool locked = r.lock == LockState::kLocked;
    if (locked) {
      ++h.locked_ticks;
      h.worst_locked_err_rad = std::max(h.worst_locked_err_rad, std::fabs(r.err_rad));
      if (h.first_lock_s < 0) {
        h.first_lock_s = r.t_s;
        h.first_lock_res_rad = r.res_abs_rad;
        h.first_lock_err_rad = r.err_rad;
      }
    }
    if (locked && prev != LockState::kLocked) ++h.entries;
    if (!locked && prev == LockState::kLocked) ++h.exits;
    prev = r.lock;
  }
  return h;
}

TEST(PhaseTracker, NeverLocksAtTwentyDegreesRmsAngleNoise) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    Scenario s;
    s.noise_deg = 20.0;
    s.duration_s = 10.0;
    s.seed = 300 + seed;
    LockHistory h = lock_history(run(s));
    std::printf("20 deg RMS noise, seed %d: %d locked ticks, %d lock entries, worst locked error "
                "%.1f deg\n",
                static_cast<int>(seed), h.locked_ticks, h.entries, h.worst_locked_err_rad * 180 / M_PI);
    EXPECT_EQ(h.locked_ticks, 0) << "seed " << seed << ": locked " << h.entries
                                 << " times, up to " << h.worst_locked_err_rad * 180 / M_PI
                                 << " deg off while locked";
  }
}

TEST(PhaseTracker, LockNeverFlapsAndStartsOnASmallResidual) {
  const double noise_deg[] = {0.0, 2.0, 5.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0};
  for (double nd : noise_deg) {
    for (uint64_t seed = 1; seed <= 2; ++seed) {
      Scenario s;
      s.noise_deg = nd;
      s.duration_s = 10.0;
      s.seed = 500 + seed + static_cast<uint64_t>(nd * 10);
      LockHistory h = lock_history(run(s));
      std::printf("noise %4.1f deg seed %d: lock entries %d exits %d, first lock at %.3f s with "
                  "mean |residual| %.3f rad and angle error %.2f deg; worst locked error %.2f deg\n",
                  nd, static_cast<int>(seed), h.entries, h.exits, h.first_lock_s, h.first_lock_res_rad,
                  h.first_lock_err_rad * 180 / M_PI, h.worst_locked_err_rad * 180 / M_PI);
      // A constant-rate magnet: the lock is entered at most once and never left.
      EXPECT_LE(h.entries, 1) << nd << " deg seed " << seed;
      EXPECT_EQ(h.exits, 0) << nd << " deg seed " << seed;
      if (h.entries > 0) {
        // Entered on the strict threshold: the mean |residual| is below 0.15 rad.
        EXPECT_LT(h.first_lock_res_rad, 0.15) << nd << " deg seed " << seed;
      }
    }
  }
}

// The gain tables, indexed by the memory length: while the memory expands,
// the alpha-beta recursion is the least-squares straight line through every
// sample so far (equally spaced), so after each sample the angle at that
// sample's time and the rate must equal that line's value and slope, here
// computed directly in double precision. An off-by-one in the table index
// (the gain of memory n - 1 used at memory n) leaves the first two samples
// exact and gives the third sample's measurement instead of the fit.
TEST(PhaseTracker, GainTableIndexIsTheMemoryLength) {
  PhaseTracker tr;
  const uint64_t t0_us = 7000000123ull;
  const double dt_s = 0.002;
  std::vector<double> ts, ys;
  Rng rng{42};
  for (int k = 0; k < 25; ++k) {
    const double t = k * dt_s;
    const double y = 0.4 + 6.0 * t + 0.03 * rng.gauss();  // ~1 Hz, 1.7 deg RMS of noise
    ts.push_back(t);
    ys.push_back(y);
    tr.on_sample(static_cast<float>(y), t0_us + static_cast<uint64_t>(k) * 2000u);
    if (k < 1) continue;
    // Least-squares line y = a + b t through samples 0..k.
    double st = 0, sy = 0, stt = 0, sty = 0;
    for (size_t i = 0; i < ts.size(); ++i) {
      st += ts[i];
      sy += ys[i];
      stt += ts[i] * ts[i];
      sty += ts[i] * ys[i];
    }
    const double n = static_cast<double>(ts.size());
    const double b = (n * sty - st * sy) / (n * stt - st * st);
    const double a = (sy - b * st) / n;
    const double fit_now = a + b * t;
    const double got = tr.predict_rad(t0_us + static_cast<uint64_t>(k) * 2000u);
    EXPECT_NEAR(wrap_pi_d(got - fit_now), 0.0, 2e-5) << "after sample " << k + 1;
    EXPECT_NEAR(tr.omega_rad_per_s(), b, 2e-3) << "after sample " << k + 1;
  }
}

TEST(PhaseTracker, LatencyCompensationPredictsAhead) {
  Scenario s;
  s.f0_hz = s.f1_hz = 2.0;
  s.latency_ms = 20.0;  // 14.4 deg at 2 Hz if not compensated
  s.duration_s = 6.0;
  std::vector<TickRecord> rec = run(s);
  double t_lock = settled_lock_s(rec, 0.0, s.duration_s);
  ASSERT_GT(t_lock, 0.0);
  EXPECT_LE(angle_rms_deg(rec, t_lock), 3.0);  // errors are against the true angle 20 ms later
}

TEST(PhaseTracker, NoiselessPredictionBetweenSamplesIsExact) {
  Scenario s;
  s.noise_deg = 0.0;
  s.f0_hz = s.f1_hz = 3.0;
  s.duration_s = 2.0;
  std::vector<TickRecord> rec = run(s);
  double t_lock = settled_lock_s(rec, 0.0, s.duration_s);
  ASSERT_GT(t_lock, 0.0);
  double worst = 0;
  for (const TickRecord& r : rec)
    if (r.t_s > t_lock + 0.5) worst = std::max(worst, std::fabs(r.err_rad));
  // Only the calibration's and atan's ~1e-4 rad errors remain.
  EXPECT_LT(worst, 1e-3);
}

TEST(PhaseTracker, StartsEmptyAndIgnoresBadSamples) {
  PhaseTracker tr;
  EXPECT_EQ(tr.lock(), LockState::kNone);
  EXPECT_EQ(tr.predict_rad(123), 0.0f);
  EXPECT_EQ(tr.freq_hz(), 0.0f);
  tr.on_sample(NAN, 1000);
  tr.on_sample(INFINITY, 1000);
  EXPECT_EQ(tr.samples(), 0u);
  EXPECT_EQ(tr.lock(), LockState::kNone);
  tr.on_sample(1.0f, 1000);
  EXPECT_EQ(tr.lock(), LockState::kAcquiring);
  tr.on_sample(1.5f, 1000);  // duplicate timestamp: ignored for the fit
  tr.on_sample(1.1f, 3000);
  EXPECT_NEAR(tr.freq_hz(), 0.1 / 0.002 / (2 * M_PI), 1e-3);  // two-point line
  EXPECT_NEAR(tr.predict_rad(5000), 1.2, 1e-5);
  float p = tr.predict_rad(1000000000ull);  // far extrapolation stays in range
  EXPECT_GE(p, 0.0f);
  EXPECT_LT(p, kTwoPi);
  tr.reset();
  EXPECT_EQ(tr.lock(), LockState::kNone);
  EXPECT_EQ(tr.samples(), 0u);
}

}  // namespace
}  // namespace meeso
