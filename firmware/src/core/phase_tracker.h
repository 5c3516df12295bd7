// Magnet-angle tracker: measured angles (~500 Hz, exact timestamps) in, the
// angle at any instant near now out (the 1 kHz DAC edges fall between
// samples), plus the signed rotation frequency and a lock state.
//
// Model: constant angular rate between samples, theta(t) = theta_ref +
// omega (t - t_ref). Each sample corrects it with an alpha-beta update on the
// wrapped residual. The gains follow the expanding-memory (growing window
// least-squares line fit) sequence, so the first samples after a start give
// the best straight-line estimate of rate and angle there is, and the
// sequence is frozen at kMemorySamples for steady tracking with little
// noise. A persistent residual bias (the magnet changed speed) shortens the
// memory again so the filter re-converges in a few tens of ms instead of
// ringing. Lock needs kLockSamples samples of memory and a small mean
// residual; samples stopping for kSampleTimeoutUs (sensor fault) or a
// persistently large residual drops the lock.
//
// Cost per sample ~21 float ops and a few compares, no divide (the 1/period
// for the rate gain is refreshed in on_tick on a tick without a sample).
#ifndef MEESO_CORE_PHASE_TRACKER_H
#define MEESO_CORE_PHASE_TRACKER_H

#include <stdint.h>

#include "firmware_types.h"

namespace meeso {

class PhaseTracker {
 public:
  static const uint16_t kMemorySamples = 64;     // steady-state memory (alpha ~0.06)
  static const uint16_t kLockSamples = 40;       // memory needed before lock (80 ms at 500 Hz)
  static const uint16_t kBoostSamples = 12;      // memory after a detected rate change
  static const uint32_t kSampleTimeoutUs = 30000;  // samples stopped -> kNone

  PhaseTracker() { reset(); }

  void reset();
  // A fresh measured angle (any range; wrapped here) at its sample time.
  void on_sample(float theta_meas_rad, uint64_t t_us);
  // Every tick: unlock when samples stop; cheap housekeeping.
  void on_tick(uint64_t now_us);
  // Theta at t_us (near now), [0, 2pi). 0 before the first sample.
  float predict_rad(uint64_t t_us) const;
  // Signed rotation frequency, averaged over ~0.25 s (the filter's own rate,
  // used for prediction, is omega_rad_per_s()).
  float freq_hz() const;
  LockState lock() const { return lock_; }

  // Diagnostics for tests and telemetry.
  float omega_rad_per_s() const { return omega_rad_per_us_ * 1e6f; }
  float mean_abs_residual_rad() const { return res_abs_; }
  uint32_t samples() const { return samples_; }
  uint16_t memory() const { return n_; }
  uint32_t boosts() const { return boosts_; }

 private:
  void start_(float theta, uint64_t t_us);

  LockState lock_;
  bool have_ref_;
  bool sample_this_tick_;
  bool refresh_inv_period_;
  uint16_t n_;             // current memory length (index into the gain table)
  uint32_t samples_;
  uint32_t boosts_;
  uint64_t t_ref_us_;      // time of theta_ref_
  float theta_ref_rad_;    // [0, 2pi)
  float omega_rad_per_us_;
  float omega_avg_rad_per_us_;  // reported rate
  float period_us_;        // smoothed sample interval
  float inv_period_us_;    // 1 / period_us_
  float res_mean_;         // smoothed residual (bias detector)
  float res_abs_;          // smoothed |residual| (lock quality)
};

}  // namespace meeso

#endif  // MEESO_CORE_PHASE_TRACKER_H
