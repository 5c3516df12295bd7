// Own float math for the control path. Everything that reaches the DAC goes
// through these functions instead of libm, so x86-64 (SSE) and the Cortex-M3
// (soft float) produce the same bits: only plain IEEE single add/sub/mul/div,
// float<->int conversions and compares, in a fixed order (CMake passes
// -ffp-contract=off, so no FMA is formed).
//
// Cost matters: on the Due each float op is a soft-float call (~40-50
// instructions, a divide ~150), so the fast paths below avoid floor/divide
// where the argument is known to be within a turn or two.
//
// Polynomial coefficients were fitted for this project (iteratively reweighted
// least squares towards minimax, evaluated in float):
//   sin: odd degree 7 on [-pi/2, pi/2], max error ~6e-7
//   atan: odd degree 9 on [0, 1],        max error ~1.2e-5 rad
#ifndef MEESO_CORE_FASTMATH_H
#define MEESO_CORE_FASTMATH_H

#include <stdint.h>

namespace meeso {

static const float kPi = 3.14159265358979f;
static const float kTwoPi = 6.28318530717959f;
static const float kHalfPi = 1.57079632679490f;
static const float kInvTwoPi = 0.159154943091895f;
static const float kDegToRad = 0.0174532925199433f;

inline bool is_finite(float x) {
  // NaN fails every compare; +-inf fails the magnitude bound.
  return x > -3.4e38f && x < 3.4e38f;
}

// Round half away from zero, saturating; NaN -> 0. Uses the exact identity
// x - trunc(x) (exact for |x| < 2^23) so no 0.49999997 + 0.5 == 1 trap.
inline int32_t round_to_int(float x) {
  if (!(x == x)) return 0;
  if (x >= 2147483520.0f) return INT32_MAX;
  if (x <= -2147483520.0f) return INT32_MIN;
  int32_t t = static_cast<int32_t>(x);
  float frac = x - static_cast<float>(t);
  if (frac >= 0.5f) return t + 1;
  if (frac <= -0.5f) return t - 1;
  return t;
}

// [0, 2pi). Fast path for arguments within one turn either side (the usual
// case: sums of wrapped angles); general path by integer turn count.
// Non-finite or absurdly large arguments (> ~1e6 turns) give 0.
inline float wrap_2pi(float x) {
  if (x >= 0.0f) {
    if (x < kTwoPi) return x;
    if (x < 2.0f * kTwoPi) {
      float r = x - kTwoPi;
      return r < kTwoPi ? r : 0.0f;
    }
  } else if (x >= -kTwoPi) {
    float r = x + kTwoPi;
    // A tiny negative x rounds up to exactly 2pi.
    return r < kTwoPi ? r : 0.0f;
  }
  if (!(x > -6.0e6f && x < 6.0e6f)) return 0.0f;
  int32_t n = static_cast<int32_t>(x * kInvTwoPi);
  float r = x - static_cast<float>(n) * kTwoPi;
  while (r < 0.0f) r += kTwoPi;
  while (r >= kTwoPi) r -= kTwoPi;
  return r;
}

// [-pi, pi).
inline float wrap_pi(float x) {
  float r = wrap_2pi(x);
  return r >= kPi ? r - kTwoPi : r;
}

// Sine of an angle in [-pi/2, pi/2].
inline float sin_poly_(float x) {
  float x2 = x * x;
  float p = -0.000183636526f;
  p = p * x2 + 0.00830632541f;
  p = p * x2 + -0.166648283f;
  p = p * x2 + 0.999996603f;
  return p * x;
}

inline float fast_sin(float rad) {
  float x = wrap_pi(rad);  // [-pi, pi)
  // Fold onto [-pi/2, pi/2] with sin(pi - x) = sin(x).
  if (x > kHalfPi) {
    x = kPi - x;
  } else if (x < -kHalfPi) {
    x = -kPi - x;
  }
  return sin_poly_(x);
}

inline float fast_cos(float rad) { return fast_sin(rad + kHalfPi); }

// atan of t in [0, 1].
inline float atan_poly_(float t) {
  float t2 = t * t;
  float p = 0.0208450817f;
  p = p * t2 + -0.0851562843f;
  p = p * t2 + 0.180159256f;
  p = p * t2 + -0.330304772f;
  p = p * t2 + 0.999866307f;
  return p * t;
}

// (-pi, pi]; atan2(0, 0) = 0 and NaN inputs give 0; one divide.
inline float fast_atan2(float y, float x) {
  float ax = x < 0.0f ? -x : x;
  float ay = y < 0.0f ? -y : y;
  if (!(ax + ay > 0.0f)) return 0.0f;  // both zero, or a NaN
  float r;
  if (ay <= ax) {
    r = atan_poly_(ay / ax);
    if (!(r == r)) return 0.0f;  // inf / inf
  } else {
    r = kHalfPi - atan_poly_(ax / ay);
  }
  if (x < 0.0f) r = kPi - r;
  if (y < 0.0f) r = -r;
  return r;
}

// Square root by Newton iterations from a power-of-two start; for set-up code
// (calibration), not the tick. sqrt(x<=0 or NaN) = 0.
inline float sqrt_newton(float x) {
  if (!(x > 0.0f)) return 0.0f;
  if (!(x < 3.4e38f)) return x;
  float g = 1.0f;
  // Bring the guess within a factor of 2 so a few iterations converge.
  float y = x;
  while (y > 4.0f) {
    y *= 0.25f;
    g *= 2.0f;
  }
  while (y < 0.25f) {
    y *= 4.0f;
    g *= 0.5f;
  }
  for (int i = 0; i < 6; ++i) g = 0.5f * (g + x / g);
  return g;
}

}  // namespace meeso

#endif  // MEESO_CORE_FASTMATH_H
