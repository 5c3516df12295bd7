// Sensor field -> magnet angle.
//
// The field of the rotating actuation magnet at the (fixed) sensor is, in the
// sensor's X/Y plane, an ellipse B = c + M u(theta) with u = (cos, sin) and c
// the static background (Earth, rig steel). The calibration is the whitening
// map W = (M M^T)^(-1/2) (optionally mirrored) and the centre c, so that
// v = W (B - c) turns at the magnet's rate along a unit circle, and
//   theta_rad = wrap_2pi(cal.zero_rad + atan2(v_y, v_x)).
//
// calibration_from_moments() gets c and W from the mean and covariance of
// samples taken over whole revolutions: mean = c, cov = M M^T / 2. Moments
// cannot tell the rotation sense of M (a dipole's in-plane field turns the
// opposite way to the magnet), hence the explicit `mirror` flag; zero_rad then
// comes from one sample at a known magnet angle (zero_rad_for()).
#ifndef MEESO_CORE_FIELD_CALIBRATION_H
#define MEESO_CORE_FIELD_CALIBRATION_H

#include <stdint.h>

#include "config.h"

namespace meeso {

// [0, 2pi). The tick's version: float only for the whitening (8 ops), the
// angle itself in integer binary angles (see fastmath.h).
float field_angle_rad(const CalConfig& cal, float bx_ut, float by_ut);
// The same angle as a binary angle (2^32 = one turn), for
// PhaseTracker::on_sample_bam() without the float round trip.
uint32_t field_angle_bam(const CalConfig& cal, float bx_ut, float by_ut);

// Sample moments of (bx, by) accumulated about the first sample (keeps float
// sums well conditioned with a large background field).
class CalMoments {
 public:
  CalMoments() { reset(); }
  void reset();
  void add(float bx_ut, float by_ut);
  uint32_t count() const { return n_; }
  float mean_x() const;
  float mean_y() const;
  // Population covariance (divide by n).
  float cov_xx() const;
  float cov_xy() const;
  float cov_yy() const;

 private:
  uint32_t n_;
  float ref_x_, ref_y_;
  float sx_, sy_, sxx_, sxy_, syy_;
};

// Fills offset and W in *cal (zero_rad untouched). Returns false and leaves
// *cal unchanged when the covariance is not positive definite (no rotation
// seen, or a degenerate line) or any input is not finite.
// mirror = true applies diag(1, -1) after the whitening, reversing the sense
// in which the whitened field turns.
bool calibration_from_moments(float mean_x_ut, float mean_y_ut, float cov_xx, float cov_xy,
                              float cov_yy, bool mirror, CalConfig* cal);
bool calibration_from_moments(const CalMoments& m, bool mirror, CalConfig* cal);

// The zero_rad that makes field_angle_rad() return theta_true_rad for the
// field (bx, by), given the offset and W already in cal. Result in [0, 2pi).
float zero_rad_for(const CalConfig& cal, float bx_ut, float by_ut, float theta_true_rad);

}  // namespace meeso

#endif  // MEESO_CORE_FIELD_CALIBRATION_H
