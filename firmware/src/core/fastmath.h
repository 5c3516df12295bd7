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
// The tick's hot path works on binary angles (BAM: uint32, 2^32 = one turn):
// wrapping is free (integer overflow), and integer multiply/divide are single
// cycle-ish on the Cortex-M3, where a soft-float op is ~50 instructions. Float
// radians appear only at the public interfaces.
//
// Polynomial coefficients were fitted for this project (iteratively reweighted
// least squares towards minimax, evaluated in float):
//   sin: odd degree 7 on [-pi/2, pi/2], max error ~6e-7
//   atan: odd degree 9 on [0, 1],        max error ~1.2e-5 rad
//   BAM sine: sin(pi/2 z), odd degree 7 in z on [-1, 1], Q30, ~6e-7
//   BAM atan: odd degree 11 on [0, 1], in BAM units, ~1.7e-6 rad
#ifndef MEESO_CORE_FASTMATH_H
#define MEESO_CORE_FASTMATH_H

#include <stdint.h>
#include <string.h>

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

// Own limits: old newlib C++ headers hide INT32_MAX without __STDC_LIMIT_MACROS.
static const int32_t kInt32Max = 2147483647;
static const int32_t kInt32Min = -2147483647 - 1;

// Round half away from zero, saturating; NaN -> 0. Uses the exact identity
// x - trunc(x) (exact for |x| < 2^23) so no 0.49999997 + 0.5 == 1 trap.
inline int32_t round_to_int(float x) {
  if (!(x == x)) return 0;
  if (x >= 2147483520.0f) return kInt32Max;
  if (x <= -2147483520.0f) return kInt32Min;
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

// ---- binary angles ----------------------------------------------------------

inline uint32_t float_bits(float f) {
  uint32_t u;
  memcpy(&u, &f, sizeof(u));
  return u;
}

// Finite test on the bit pattern (no float compare call on the Due).
inline bool finite_bits(float f) { return (float_bits(f) & 0x7f800000u) != 0x7f800000u; }

static const float kRadToBam28 = 42722829.7f;              // 2^28 / 2pi
static const float kBamToRad24 = kTwoPi / 16777216.0f;     // 2pi / 2^24 (exact scaling)
static const float kDegToBam28 = 745654.044f;              // 2^28 / 360
static const uint32_t kBamHalfTurn = 0x80000000u;
static const uint32_t kBamQuarterTurn = 0x40000000u;

// Radians (any finite value) -> BAM; non-finite -> 0. 28 bits of the turn are
// kept (2.3e-8 rad). The fast path covers |rad| < 50 (~8 turns), where the
// scaled value fits an int32; the bit-pattern test avoids a float compare.
inline uint32_t rad_to_bam(float rad) {
  uint32_t mag = float_bits(rad) & 0x7fffffffu;
  if (mag >= 0x42480000u) {  // |rad| >= 50.0f, or not finite
    if (mag >= 0x7f800000u) return 0;
    rad = wrap_2pi(rad);
  }
  return static_cast<uint32_t>(static_cast<int32_t>(rad * kRadToBam28)) << 4;
}

// Degrees (any finite value) -> BAM, as rad_to_bam; fast path |deg| < 2048.
inline uint32_t deg_to_bam(float deg) {
  uint32_t mag = float_bits(deg) & 0x7fffffffu;
  if (mag >= 0x45000000u) {  // |deg| >= 2048.0f, or not finite
    if (mag >= 0x7f800000u) return 0;
    return rad_to_bam(deg * kDegToRad);
  }
  return static_cast<uint32_t>(static_cast<int32_t>(deg * kDegToBam28)) << 4;
}

// BAM -> radians in [0, 2pi) (24 bits of the turn: 3.7e-7 rad).
inline float bam_to_rad(uint32_t b) {
  return static_cast<float>(static_cast<int32_t>(b >> 8)) * kBamToRad24;
}

inline int32_t mul_q30(int32_t a, int32_t b) {
  return static_cast<int32_t>((static_cast<int64_t>(a) * b) >> 30);
}

// sin of a binary angle, Q30 (2^30 = 1.0).
inline int32_t bam_sin_q30(uint32_t b) {
  // As signed, b is the angle in [-pi, pi) with pi = 2^31; fold onto
  // [-pi/2, pi/2] (sin(pi - x) = sin(x)), where z = x / (pi/2) is Q30.
  int64_t x = static_cast<int32_t>(b);
  if (x > static_cast<int64_t>(kBamQuarterTurn)) {
    x = static_cast<int64_t>(kBamHalfTurn) - x;
  } else if (x < -static_cast<int64_t>(kBamQuarterTurn)) {
    x = -static_cast<int64_t>(kBamHalfTurn) - x;
  }
  int32_t z = static_cast<int32_t>(x);
  int32_t z2 = mul_q30(z, z);
  int32_t p = -4652625;
  p = mul_q30(p, z2) + 85291977;
  p = mul_q30(p, z2) + -693522166;
  p = mul_q30(p, z2) + 1686624005;
  return mul_q30(p, z);
}

inline int32_t bam_cos_q30(uint32_t b) { return bam_sin_q30(b + kBamQuarterTurn); }

// atan(t) in BAM for t = t_q16 / 2^16 in [0, 1]: [0, 2^29].
inline uint32_t atan_bam_q16_(uint32_t t_q16) {
  int32_t t = static_cast<int32_t>(t_q16 << 14);  // Q30
  int32_t t2 = mul_q30(t, t);
  int32_t p = -8010781;
  p = mul_q30(p, t2) + 35987870;
  p = mul_q30(p, t2) + -79585073;
  p = mul_q30(p, t2) + 132297470;
  p = mul_q30(p, t2) + -227369414;
  p = mul_q30(p, t2) + 683549703;
  return static_cast<uint32_t>(mul_q30(p, t));
}

// atan2(y, x) as a binary angle, from the float bit patterns: the two
// mantissas are aligned to a common exponent as 16-bit integers (the larger
// in [2^15, 2^16)), so the only divide is a hardware integer one. Accuracy
// ~3e-5 rad (16-bit operands). (0, 0), NaN or inf inputs -> 0; denormals
// count as 0.
inline uint32_t atan2_bam(float y, float x) {
  uint32_t ux = float_bits(x), uy = float_bits(y);
  int32_t ex = static_cast<int32_t>((ux >> 23) & 0xffu);
  int32_t ey = static_cast<int32_t>((uy >> 23) & 0xffu);
  if (ex == 0xff || ey == 0xff) return 0;
  uint32_t mx = ex ? ((ux & 0x7fffffu) | 0x800000u) : 0u;
  uint32_t my = ey ? ((uy & 0x7fffffu) | 0x800000u) : 0u;
  int32_t e = ex > ey ? ex : ey;
  if (e == 0) return 0;
  int32_t sx = e - ex + 8, sy = e - ey + 8;
  uint32_t ax = sx < 32 ? mx >> sx : 0u;
  uint32_t ay = sy < 32 ? my >> sy : 0u;
  uint32_t r;
  if (ay <= ax) {
    r = atan_bam_q16_((ay << 16) / ax);
  } else {
    r = kBamQuarterTurn - atan_bam_q16_((ax << 16) / ay);
  }
  if (ux >> 31) r = kBamHalfTurn - r;  // x < 0
  if (uy >> 31) r = 0u - r;            // y < 0
  return r;
}

}  // namespace meeso

#endif  // MEESO_CORE_FASTMATH_H
