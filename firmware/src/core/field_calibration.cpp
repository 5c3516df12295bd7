#include "field_calibration.h"

#include "fastmath.h"

namespace meeso {

namespace {

uint32_t whitened_bam(const CalConfig& cal, float bx_ut, float by_ut) {
  float dx = bx_ut - cal.offset_x_ut;
  float dy = by_ut - cal.offset_y_ut;
  float vx = cal.w_xx * dx + cal.w_xy * dy;
  float vy = cal.w_yx * dx + cal.w_yy * dy;
  return atan2_bam(vy, vx);
}

float whitened_angle(const CalConfig& cal, float bx_ut, float by_ut) {
  float dx = bx_ut - cal.offset_x_ut;
  float dy = by_ut - cal.offset_y_ut;
  float vx = cal.w_xx * dx + cal.w_xy * dy;
  float vy = cal.w_yx * dx + cal.w_yy * dy;
  return fast_atan2(vy, vx);
}

}  // namespace

uint32_t field_angle_bam(const CalConfig& cal, float bx_ut, float by_ut) {
  return whitened_bam(cal, bx_ut, by_ut) + rad_to_bam(cal.zero_rad);
}

float field_angle_rad(const CalConfig& cal, float bx_ut, float by_ut) {
  return bam_to_rad(field_angle_bam(cal, bx_ut, by_ut));
}

void CalMoments::reset() {
  n_ = 0;
  ref_x_ = ref_y_ = 0.0f;
  sx_ = sy_ = sxx_ = sxy_ = syy_ = 0.0f;
}

void CalMoments::add(float bx_ut, float by_ut) {
  if (n_ == 0) {
    ref_x_ = bx_ut;
    ref_y_ = by_ut;
  }
  float dx = bx_ut - ref_x_;
  float dy = by_ut - ref_y_;
  sx_ += dx;
  sy_ += dy;
  sxx_ += dx * dx;
  sxy_ += dx * dy;
  syy_ += dy * dy;
  ++n_;
}

float CalMoments::mean_x() const {
  return n_ ? ref_x_ + sx_ / static_cast<float>(n_) : 0.0f;
}

float CalMoments::mean_y() const {
  return n_ ? ref_y_ + sy_ / static_cast<float>(n_) : 0.0f;
}

float CalMoments::cov_xx() const {
  if (!n_) return 0.0f;
  float inv = 1.0f / static_cast<float>(n_);
  float m = sx_ * inv;
  return sxx_ * inv - m * m;
}

float CalMoments::cov_xy() const {
  if (!n_) return 0.0f;
  float inv = 1.0f / static_cast<float>(n_);
  return sxy_ * inv - (sx_ * inv) * (sy_ * inv);
}

float CalMoments::cov_yy() const {
  if (!n_) return 0.0f;
  float inv = 1.0f / static_cast<float>(n_);
  float m = sy_ * inv;
  return syy_ * inv - m * m;
}

bool calibration_from_moments(float mean_x_ut, float mean_y_ut, float cov_xx, float cov_xy,
                              float cov_yy, bool mirror, CalConfig* cal) {
  if (!cal || !is_finite(mean_x_ut) || !is_finite(mean_y_ut) || !is_finite(cov_xx) ||
      !is_finite(cov_xy) || !is_finite(cov_yy)) {
    return false;
  }
  // S = M M^T = 2 cov. For a 2x2 SPD S with s = sqrt(det S) and
  // t = sqrt(tr S + 2 s): sqrt(S) = (S + s I) / t, so
  // S^(-1/2) = t (S + s I)^(-1) = t / det(S + s I) * adj(S + s I).
  float a = 2.0f * cov_xx;
  float b = 2.0f * cov_xy;
  float d = 2.0f * cov_yy;
  float det = a * d - b * b;
  if (!(a > 0.0f) || !(d > 0.0f) || !(det > 0.0f)) return false;
  // Reject a nearly flat ellipse: the angle would be ill defined along it.
  float tr = a + d;
  if (!(det > 1e-6f * tr * tr)) return false;
  float s = sqrt_newton(det);
  float t = sqrt_newton(tr + 2.0f * s);
  float pa = a + s;
  float pd = d + s;
  float pdet = pa * pd - b * b;
  if (!(pdet > 0.0f) || !(t > 0.0f)) return false;
  float k = t / pdet;
  float wxx = k * pd;
  float wxy = -k * b;
  float wyx = -k * b;
  float wyy = k * pa;
  if (mirror) {
    wyx = -wyx;
    wyy = -wyy;
  }
  cal->offset_x_ut = mean_x_ut;
  cal->offset_y_ut = mean_y_ut;
  cal->w_xx = wxx;
  cal->w_xy = wxy;
  cal->w_yx = wyx;
  cal->w_yy = wyy;
  return true;
}

bool calibration_from_moments(const CalMoments& m, bool mirror, CalConfig* cal) {
  if (m.count() < 8) return false;
  return calibration_from_moments(m.mean_x(), m.mean_y(), m.cov_xx(), m.cov_xy(), m.cov_yy(),
                                  mirror, cal);
}

float zero_rad_for(const CalConfig& cal, float bx_ut, float by_ut, float theta_true_rad) {
  return wrap_2pi(theta_true_rad - whitened_angle(cal, bx_ut, by_ut));
}

}  // namespace meeso
