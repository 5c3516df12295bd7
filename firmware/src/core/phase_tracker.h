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
// All state is integer: angles are binary angles (uint32, 2^32 = one turn, so
// wrapping is free), the rate is BAM per microsecond in Q8. On the Due this
// keeps a sample update to a few dozen integer instructions; float radians
// only appear at the interface (one conversion each way).
#ifndef MEESO_CORE_PHASE_TRACKER_H
#define MEESO_CORE_PHASE_TRACKER_H

#include <stdint.h>

#include "firmware_types.h"

namespace meeso {

class PhaseTracker {
 public:
  static const uint16_t kMemorySamples = 64;       // steady-state memory (alpha ~0.06)
  static const uint16_t kLockSamples = 40;         // memory needed before lock (80 ms at 500 Hz)
  static const uint16_t kBoostSamples = 12;        // memory after a detected rate change
  static const uint32_t kSampleTimeoutUs = 30000;  // samples stopped -> kNone

  PhaseTracker() { reset(); }

  void reset();
  // A fresh measured angle (any finite value; wrapped here) at its sample time.
  void on_sample(float theta_meas_rad, uint64_t t_us);
  void on_sample_bam(uint32_t theta_meas_bam, uint64_t t_us);
  // Every tick: unlock when samples stop.
  void on_tick(uint64_t now_us);
  // Theta at t_us (near now), [0, 2pi). 0 before the first sample.
  float predict_rad(uint64_t t_us) const;
  uint32_t predict_bam(uint64_t t_us) const;
  // Signed rotation frequency, averaged over ~0.25 s (the filter's own rate,
  // used for prediction, is omega_rad_per_s()).
  float freq_hz() const;
  LockState lock() const { return lock_; }

  // Diagnostics for tests and telemetry.
  float omega_rad_per_s() const;
  float mean_abs_residual_rad() const;
  uint32_t samples() const { return samples_; }
  uint16_t memory() const { return n_; }
  uint32_t boosts() const { return boosts_; }

 private:
  void start_(uint32_t theta, uint64_t t_us);

  LockState lock_;
  bool have_ref_;
  uint16_t n_;              // current memory length (index into the gain tables)
  uint32_t samples_;
  uint32_t boosts_;
  uint64_t t_ref_us_;       // time of theta_ref_
  uint32_t theta_ref_;      // BAM
  int32_t omega_q8_;        // BAM per us, Q8
  int32_t omega_avg_q8_;    // reported rate
  uint32_t period_q4_us_;   // smoothed sample interval, us Q4 (0 = not yet known)
  uint32_t inv_period_q24_; // 2^24 / period_us
  int32_t res_mean_;        // smoothed residual, BAM (rate-change detector)
  uint32_t res_abs_;        // smoothed |residual|, BAM (lock quality)
};

}  // namespace meeso

#endif  // MEESO_CORE_PHASE_TRACKER_H
