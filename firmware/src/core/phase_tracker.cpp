#include "phase_tracker.h"

#include "fastmath.h"

namespace meeso {

namespace {

// Expanding-memory degree-1 filter gains for memory n (n >= 1), Q30: the
// least-squares line through the last n+1 equally spaced samples, in
// recursive form. alpha corrects the angle, beta * residual / period the rate.
constexpr int32_t alpha_q30(int n) {
  return static_cast<int32_t>((static_cast<int64_t>(2 * (2 * n + 1)) << 30) /
                              (static_cast<int64_t>(n + 1) * (n + 2)));
}
constexpr int32_t beta_q30(int n) {
  return static_cast<int32_t>((static_cast<int64_t>(6) << 30) /
                              (static_cast<int64_t>(n + 1) * (n + 2)));
}

#define MEESO_G4(f, b) f(b), f(b + 1), f(b + 2), f(b + 3)
#define MEESO_G16(f, b) MEESO_G4(f, b), MEESO_G4(f, b + 4), MEESO_G4(f, b + 8), MEESO_G4(f, b + 12)
#define MEESO_G64(f) MEESO_G16(f, 0), MEESO_G16(f, 16), MEESO_G16(f, 32), MEESO_G16(f, 48)
// Index n = 0..64 (index 0 unused: the first sample initialises the state).
const int32_t kAlpha[PhaseTracker::kMemorySamples + 1] = {MEESO_G64(alpha_q30), alpha_q30(64)};
const int32_t kBeta[PhaseTracker::kMemorySamples + 1] = {MEESO_G64(beta_q30), beta_q30(64)};
#undef MEESO_G64
#undef MEESO_G16
#undef MEESO_G4

// Mean |residual| (IIR over 16 samples) thresholds, BAM (2^32 / 2pi per rad).
// With 2 deg RMS angle noise it settles near 0.03 rad; a noisy but usable
// sensor still locks.
const uint32_t kLockAbsBam = 102534791u;    // 0.15 rad
const uint32_t kUnlockAbsBam = 239247846u;  // 0.35 rad
// Smoothed residual bias that means the rate changed: ~5 sigma of the
// smoothed mean at 2 deg noise, reached within ~10 samples of a 1 Hz step.
const int32_t kBiasBam = 20506958;  // 0.03 rad
// Residual clamp for the update while locked.
const int32_t kResidualClampBam = 341782638;  // 0.5 rad
// Elapsed times beyond this are clamped (they only occur once samples stopped).
const int64_t kMaxExtrapolateUs = 2000000;

int32_t elapsed_us(uint64_t t_us, uint64_t ref_us) {
  int64_t d = static_cast<int64_t>(t_us - ref_us);
  if (d > kMaxExtrapolateUs) d = kMaxExtrapolateUs;
  if (d < -kMaxExtrapolateUs) d = -kMaxExtrapolateUs;
  return static_cast<int32_t>(d);
}

// Angles wrap modulo one turn: the int64 -> uint32 conversion is that modulo.
uint32_t advance(uint32_t theta, int32_t omega_q8, int32_t dt_us) {
  return theta + static_cast<uint32_t>((static_cast<int64_t>(omega_q8) * dt_us) >> 8);
}

int32_t clamp_i32(int64_t v) {
  if (v > kInt32Max) return kInt32Max;
  if (v < -kInt32Max) return -kInt32Max;
  return static_cast<int32_t>(v);
}

// Hz per (BAM/us Q8) and rad/s per (BAM/us Q8).
const float kHzPerOmegaQ8 = 1e6f / 4294967296.0f / 256.0f;
const float kRadPerSPerOmegaQ8 = kTwoPi * kHzPerOmegaQ8;
const float kRadPerBam = kTwoPi / 4294967296.0f;

}  // namespace

void PhaseTracker::reset() {
  lock_ = LockState::kNone;
  have_ref_ = false;
  n_ = 0;
  samples_ = 0;
  boosts_ = 0;
  t_ref_us_ = 0;
  theta_ref_ = 0;
  omega_q8_ = 0;
  omega_avg_q8_ = 0;
  period_q4_us_ = 0;
  inv_period_q24_ = 0;
  res_mean_ = 0;
  res_abs_ = kUnlockAbsBam;
}

void PhaseTracker::start_(uint32_t theta, uint64_t t_us) {
  have_ref_ = true;
  lock_ = LockState::kAcquiring;
  n_ = 1;
  t_ref_us_ = t_us;
  theta_ref_ = theta;
  omega_q8_ = 0;
  omega_avg_q8_ = 0;
  period_q4_us_ = 0;
  inv_period_q24_ = 0;
  res_mean_ = 0;
  res_abs_ = kUnlockAbsBam;
}

void PhaseTracker::on_sample(float theta_meas_rad, uint64_t t_us) {
  if (!finite_bits(theta_meas_rad)) return;
  on_sample_bam(rad_to_bam(theta_meas_rad), t_us);
}

void PhaseTracker::on_sample_bam(uint32_t meas, uint64_t t_us) {
  ++samples_;
  if (!have_ref_) {
    start_(meas, t_us);
    return;
  }
  if (t_us <= t_ref_us_) return;  // out of order or duplicate: ignore
  int32_t dt = elapsed_us(t_us, t_ref_us_);
  uint32_t dt_q4 = static_cast<uint32_t>(dt) << 4;
  if (period_q4_us_ == 0) {
    period_q4_us_ = dt_q4;
  } else if (dt_q4 < 2u * period_q4_us_ && 2u * dt_q4 > period_q4_us_) {
    // Track slow changes of the sample interval, ignoring gaps.
    period_q4_us_ = static_cast<uint32_t>(static_cast<int32_t>(period_q4_us_) +
                                          ((static_cast<int32_t>(dt_q4) - static_cast<int32_t>(period_q4_us_)) >> 4));
  }
  // 2^24 / period_us (a hardware divide). The period is floored at 500 us for
  // the gain so the rate update below cannot overflow int64.
  inv_period_q24_ = (1u << 28) / (period_q4_us_ > 8000u ? period_q4_us_ : 8000u);

  uint32_t predicted = advance(theta_ref_, omega_q8_, dt);
  int32_t r = static_cast<int32_t>(meas - predicted);  // wrapped to [-pi, pi)
  // Once locked, one wild sample (a glitch, a bit error) may move the estimate
  // only a little: the update sees the residual clamped. Rate changes build
  // residuals gradually and stay far below the clamp; |r| itself still feeds
  // the lock-quality average, so sustained garbage unlocks.
  int32_t ru = r;
  if (lock_ == LockState::kLocked) {
    if (ru > kResidualClampBam) ru = kResidualClampBam;
    if (ru < -kResidualClampBam) ru = -kResidualClampBam;
  }
  theta_ref_ = predicted + static_cast<uint32_t>(mul_q30(kAlpha[n_], ru));
  // d omega (BAM/us Q8) = beta r 2^8 / period = (beta r 2^16) (2^24 / period) / 2^32
  int64_t br_q16 = (static_cast<int64_t>(kBeta[n_]) * ru) >> 14;
  omega_q8_ = clamp_i32(static_cast<int64_t>(omega_q8_) + ((br_q16 * inv_period_q24_) >> 32));
  t_ref_us_ = t_us;
  if (n_ < kMemorySamples) ++n_;
  if (n_ == 2) omega_avg_q8_ = omega_q8_;  // start the average from the two-point rate
  // The filter's rate is noisy at steady state (~0.01 Hz RMS at 2 deg);
  // telemetry and status get it averaged over 128 samples.
  omega_avg_q8_ += static_cast<int32_t>((static_cast<int64_t>(omega_q8_) - omega_avg_q8_) >> 7);

  res_mean_ += (ru >> 4) - (res_mean_ >> 4);
  uint32_t ar = r < 0 ? static_cast<uint32_t>(-(r + 1)) + 1u : static_cast<uint32_t>(r);
  res_abs_ = res_abs_ - (res_abs_ >> 4) + (ar >> 4);

  int32_t bias = res_mean_ < 0 ? -res_mean_ : res_mean_;
  if (bias > kBiasBam && n_ > kBoostSamples + 16) {
    n_ = kBoostSamples;
    res_mean_ = 0;
    ++boosts_;
  }
  if (lock_ == LockState::kLocked) {
    if (res_abs_ > kUnlockAbsBam) {
      lock_ = LockState::kAcquiring;
      if (n_ > kBoostSamples) n_ = kBoostSamples;
    }
  } else if (n_ >= kLockSamples && res_abs_ < kLockAbsBam) {
    lock_ = LockState::kLocked;
  }
}

void PhaseTracker::on_tick(uint64_t now_us) {
  if (!have_ref_) return;
  if (now_us > t_ref_us_ && now_us - t_ref_us_ > kSampleTimeoutUs) reset();
}

uint32_t PhaseTracker::predict_bam(uint64_t t_us) const {
  if (!have_ref_) return 0;
  return advance(theta_ref_, omega_q8_, elapsed_us(t_us, t_ref_us_));
}

float PhaseTracker::predict_rad(uint64_t t_us) const { return bam_to_rad(predict_bam(t_us)); }

float PhaseTracker::freq_hz() const { return static_cast<float>(omega_avg_q8_) * kHzPerOmegaQ8; }

float PhaseTracker::omega_rad_per_s() const { return static_cast<float>(omega_q8_) * kRadPerSPerOmegaQ8; }

float PhaseTracker::mean_abs_residual_rad() const { return static_cast<float>(res_abs_) * kRadPerBam; }

}  // namespace meeso
