#include "phase_tracker.h"

#include "fastmath.h"

namespace meeso {

namespace {

// Expanding-memory degree-1 filter gains for memory n (n >= 1): the
// least-squares line through the last n+1 equally spaced samples, in
// recursive form. alpha corrects the angle, beta * residual / period the rate.
constexpr float alpha_of(int n) {
  return 2.0f * static_cast<float>(2 * n + 1) /
         (static_cast<float>(n + 1) * static_cast<float>(n + 2));
}
constexpr float beta_of(int n) {
  return 6.0f / (static_cast<float>(n + 1) * static_cast<float>(n + 2));
}

#define MEESO_G4(f, b) f(b), f(b + 1), f(b + 2), f(b + 3)
#define MEESO_G16(f, b) MEESO_G4(f, b), MEESO_G4(f, b + 4), MEESO_G4(f, b + 8), MEESO_G4(f, b + 12)
#define MEESO_G64(f) MEESO_G16(f, 0), MEESO_G16(f, 16), MEESO_G16(f, 32), MEESO_G16(f, 48)
// Index n = 0..64 (index 0 unused: the first sample initialises the state).
const float kAlpha[PhaseTracker::kMemorySamples + 1] = {MEESO_G64(alpha_of), alpha_of(64)};
const float kBeta[PhaseTracker::kMemorySamples + 1] = {MEESO_G64(beta_of), beta_of(64)};
#undef MEESO_G64
#undef MEESO_G16
#undef MEESO_G4

// Mean |residual| (IIR over ~16 samples) thresholds. With 2 deg RMS angle
// noise it settles near 0.03 rad; a noisy but usable sensor still locks.
const float kLockAbsRad = 0.15f;
const float kUnlockAbsRad = 0.35f;
// Smoothed residual bias that means the rate changed: ~5 sigma of the
// smoothed mean at 2 deg noise, reached within ~10 samples of a 1 Hz step.
const float kBiasRad = 0.03f;
const float kSmooth = 1.0f / 16.0f;
const float kRateSmooth = 1.0f / 128.0f;
// Elapsed times beyond this are clamped before the float conversion (they only
// occur once samples have stopped).
const int64_t kMaxExtrapolateUs = 2000000;

float elapsed_us(uint64_t t_us, uint64_t ref_us) {
  int64_t d = static_cast<int64_t>(t_us - ref_us);
  if (d > kMaxExtrapolateUs) d = kMaxExtrapolateUs;
  if (d < -kMaxExtrapolateUs) d = -kMaxExtrapolateUs;
  return static_cast<float>(static_cast<int32_t>(d));
}

}  // namespace

void PhaseTracker::reset() {
  lock_ = LockState::kNone;
  have_ref_ = false;
  sample_this_tick_ = false;
  refresh_inv_period_ = false;
  n_ = 0;
  samples_ = 0;
  boosts_ = 0;
  t_ref_us_ = 0;
  theta_ref_rad_ = 0.0f;
  omega_rad_per_us_ = 0.0f;
  omega_avg_rad_per_us_ = 0.0f;
  period_us_ = 0.0f;
  inv_period_us_ = 0.0f;
  res_mean_ = 0.0f;
  res_abs_ = kUnlockAbsRad;
}

void PhaseTracker::start_(float theta, uint64_t t_us) {
  have_ref_ = true;
  lock_ = LockState::kAcquiring;
  n_ = 1;
  t_ref_us_ = t_us;
  theta_ref_rad_ = theta;
  omega_rad_per_us_ = 0.0f;
  omega_avg_rad_per_us_ = 0.0f;
  period_us_ = 0.0f;
  inv_period_us_ = 0.0f;
  res_mean_ = 0.0f;
  res_abs_ = kUnlockAbsRad;
}

void PhaseTracker::on_sample(float theta_meas_rad, uint64_t t_us) {
  if (!is_finite(theta_meas_rad)) return;
  float meas = wrap_2pi(theta_meas_rad);
  sample_this_tick_ = true;
  ++samples_;
  if (!have_ref_) {
    start_(meas, t_us);
    return;
  }
  if (t_us <= t_ref_us_) return;  // out of order or duplicate: ignore
  float dt = elapsed_us(t_us, t_ref_us_);
  if (period_us_ == 0.0f) {
    // Second sample of a start: the only divide on the sample path.
    period_us_ = dt;
    inv_period_us_ = 1.0f / dt;
  } else if (dt < 2.0f * period_us_ && dt > 0.5f * period_us_) {
    // Track slow changes of the sample interval, ignoring gaps.
    period_us_ += (dt - period_us_) * kSmooth;
    refresh_inv_period_ = true;
  }
  float predicted = theta_ref_rad_ + omega_rad_per_us_ * dt;
  float r = wrap_pi(meas - predicted);
  theta_ref_rad_ = wrap_2pi(predicted + kAlpha[n_] * r);
  omega_rad_per_us_ += kBeta[n_] * inv_period_us_ * r;
  t_ref_us_ = t_us;
  if (n_ < kMemorySamples) ++n_;
  if (n_ == 2) omega_avg_rad_per_us_ = omega_rad_per_us_;  // start from the two-point rate

  // The reported rate: the filter's rate is noisy at steady state (~0.01 Hz
  // RMS at 2 deg noise); telemetry and status get it averaged further.
  omega_avg_rad_per_us_ += (omega_rad_per_us_ - omega_avg_rad_per_us_) * kRateSmooth;

  res_mean_ += (r - res_mean_) * kSmooth;
  float ar = r < 0.0f ? -r : r;
  res_abs_ += (ar - res_abs_) * kSmooth;

  float bias = res_mean_ < 0.0f ? -res_mean_ : res_mean_;
  if (bias > kBiasRad && n_ > kBoostSamples + 16) {
    n_ = kBoostSamples;
    res_mean_ = 0.0f;
    ++boosts_;
  }
  if (lock_ == LockState::kLocked) {
    if (res_abs_ > kUnlockAbsRad) {
      lock_ = LockState::kAcquiring;
      if (n_ > kBoostSamples) n_ = kBoostSamples;
    }
  } else if (n_ >= kLockSamples && res_abs_ < kLockAbsRad) {
    lock_ = LockState::kLocked;
  }
}

void PhaseTracker::on_tick(uint64_t now_us) {
  bool had_sample = sample_this_tick_;
  sample_this_tick_ = false;
  if (!have_ref_) return;
  if (now_us > t_ref_us_ && now_us - t_ref_us_ > kSampleTimeoutUs) {
    reset();
    return;
  }
  if (!had_sample && refresh_inv_period_) {
    // The divide lives on a tick without a sample, keeping the worst tick short.
    inv_period_us_ = 1.0f / period_us_;
    refresh_inv_period_ = false;
  }
}

float PhaseTracker::predict_rad(uint64_t t_us) const {
  if (!have_ref_) return 0.0f;
  return wrap_2pi(theta_ref_rad_ + omega_rad_per_us_ * elapsed_us(t_us, t_ref_us_));
}

float PhaseTracker::freq_hz() const {
  // rad/us -> Hz: 1e6 / (2 pi).
  return omega_avg_rad_per_us_ * (1e6f * kInvTwoPi);
}

}  // namespace meeso
