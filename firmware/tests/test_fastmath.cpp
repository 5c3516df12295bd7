// fastmath against libm (double) references: accuracy, ranges, special values.
#include <gtest/gtest.h>

// The references are double (libm); mixing them with the float results is the point.
#pragma GCC diagnostic ignored "-Wdouble-promotion"

#include <cmath>
#include <limits>

#include "fastmath.h"

namespace meeso {
namespace {

TEST(Fastmath, ConstantsMatchPi) {
  EXPECT_NEAR(kPi, M_PI, 1e-7);
  EXPECT_NEAR(kTwoPi, 2.0 * M_PI, 1e-6);
  EXPECT_NEAR(kHalfPi, M_PI / 2.0, 1e-7);
  EXPECT_NEAR(kDegToRad * 180.0f, M_PI, 1e-6);
}

TEST(Fastmath, SinAndCosWithin1e5OverManyTurns) {
  double worst_sin = 0.0, worst_cos = 0.0;
  for (int i = -200000; i <= 200000; ++i) {
    float x = static_cast<float>(i) * 1.0e-4f;  // [-20, 20] rad
    double xs = static_cast<double>(x);
    worst_sin = std::max(worst_sin, std::fabs(static_cast<double>(fast_sin(x)) - std::sin(xs)));
    worst_cos = std::max(worst_cos, std::fabs(static_cast<double>(fast_cos(x)) - std::cos(xs)));
  }
  std::printf("fast_sin max error %.3g, fast_cos max error %.3g over [-20, 20] rad\n", worst_sin,
              worst_cos);
  EXPECT_LT(worst_sin, 1e-5);
  EXPECT_LT(worst_cos, 1e-5);
}

TEST(Fastmath, SinExactAnchorsAndBounds) {
  EXPECT_EQ(fast_sin(0.0f), 0.0f);
  EXPECT_NEAR(fast_sin(kHalfPi), 1.0f, 5e-6);
  EXPECT_NEAR(fast_sin(-kHalfPi), -1.0f, 5e-6);
  for (int i = 0; i < 10000; ++i) {
    float s = fast_sin(static_cast<float>(i) * 0.01f);
    EXPECT_LE(std::fabs(s), 1.0f + 1e-6f);
  }
}

TEST(Fastmath, Atan2Within2e5AllQuadrantsAndRadii) {
  double worst = 0.0;
  const float radii[] = {1e-6f, 1e-3f, 1.0f, 37.5f, 1e4f, 1e7f};
  for (float r : radii) {
    for (int i = 0; i < 20000; ++i) {
      double a = -M_PI + (2.0 * M_PI) * (i + 0.5) / 20000.0;
      float x = static_cast<float>(r * std::cos(a));
      float y = static_cast<float>(r * std::sin(a));
      double ref = std::atan2(static_cast<double>(y), static_cast<double>(x));
      double err = std::fabs(fast_atan2(y, x) - ref);
      worst = std::max(worst, err);
    }
  }
  std::printf("fast_atan2 max error %.3g rad\n", worst);
  EXPECT_LT(worst, 2e-5);
}

TEST(Fastmath, Atan2SpecialValues) {
  EXPECT_EQ(fast_atan2(0.0f, 0.0f), 0.0f);
  EXPECT_EQ(fast_atan2(0.0f, 1.0f), 0.0f);
  EXPECT_NEAR(fast_atan2(1.0f, 0.0f), M_PI / 2, 1e-6);
  EXPECT_NEAR(fast_atan2(-1.0f, 0.0f), -M_PI / 2, 1e-6);
  EXPECT_NEAR(fast_atan2(0.0f, -1.0f), M_PI, 1e-6);
  EXPECT_NEAR(fast_atan2(1.0f, 1.0f), M_PI / 4, 2e-5);
  EXPECT_NEAR(fast_atan2(-1.0f, -1.0f), -3 * M_PI / 4, 2e-5);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(fast_atan2(nan, 1.0f), 0.0f);
  EXPECT_EQ(fast_atan2(1.0f, nan), 0.0f);
  EXPECT_EQ(fast_atan2(nan, nan), 0.0f);
  EXPECT_EQ(fast_atan2(inf, inf), 0.0f);
  EXPECT_NEAR(fast_atan2(inf, 1.0f), M_PI / 2, 1e-6);
}

TEST(Fastmath, Wrap2piRangeAndValue) {
  const float xs[] = {0.0f, 1e-8f, -1e-8f, -1e-30f, 3.0f, 6.2831855f, -6.2831855f, 12.0f, -12.0f,
                      100.0f, -100.0f, 12345.678f, -98765.43f, 1e6f};
  for (float x : xs) {
    float w = wrap_2pi(x);
    EXPECT_GE(w, 0.0f) << x;
    EXPECT_LT(w, kTwoPi) << x;
    double ref = std::fmod(static_cast<double>(x), 2.0 * M_PI);
    if (ref < 0) ref += 2.0 * M_PI;
    // Circular distance: near 0/2pi both ends are the same angle.
    double d = std::fabs(w - ref);
    d = std::min(d, 2.0 * M_PI - d);
    EXPECT_LT(d, 1e-6 * std::max(1.0, std::fabs(static_cast<double>(x)))) << x;
  }
  EXPECT_EQ(wrap_2pi(std::numeric_limits<float>::quiet_NaN()), 0.0f);
  EXPECT_EQ(wrap_2pi(std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_EQ(wrap_2pi(-std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_EQ(wrap_2pi(1e30f), 0.0f);
}

TEST(Fastmath, WrapPiRange) {
  for (int i = -5000; i <= 5000; ++i) {
    float x = static_cast<float>(i) * 0.01f;
    float w = wrap_pi(x);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::cos(static_cast<double>(w)), std::cos(static_cast<double>(x)), 1e-5);
    EXPECT_NEAR(std::sin(static_cast<double>(w)), std::sin(static_cast<double>(x)), 1e-5);
  }
  EXPECT_NEAR(wrap_pi(kPi + 0.1f), -kPi + 0.1f, 1e-6);
}

TEST(Fastmath, RoundToIntHalfAwayFromZero) {
  EXPECT_EQ(round_to_int(0.0f), 0);
  EXPECT_EQ(round_to_int(0.5f), 1);
  EXPECT_EQ(round_to_int(-0.5f), -1);
  EXPECT_EQ(round_to_int(0.49999997f), 0);  // the +0.5 trap
  EXPECT_EQ(round_to_int(-0.49999997f), 0);
  EXPECT_EQ(round_to_int(1.5f), 2);
  EXPECT_EQ(round_to_int(2.5f), 3);
  EXPECT_EQ(round_to_int(-2.5f), -3);
  EXPECT_EQ(round_to_int(2047.4999f), 2047);
  EXPECT_EQ(round_to_int(8388609.0f), 8388609);
  EXPECT_EQ(round_to_int(1e10f), INT32_MAX);
  EXPECT_EQ(round_to_int(-1e10f), INT32_MIN);
  EXPECT_EQ(round_to_int(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(round_to_int(std::numeric_limits<float>::infinity()), INT32_MAX);
}

TEST(Fastmath, SqrtNewtonRelative1e6) {
  const float xs[] = {1e-12f, 1e-6f, 0.01f, 0.5f, 1.0f, 2.0f, 3.0f, 1234.5f, 1e6f, 3e12f, 1e30f};
  for (float x : xs) {
    double ref = std::sqrt(static_cast<double>(x));
    EXPECT_NEAR(sqrt_newton(x), ref, 1e-6 * ref) << x;
  }
  EXPECT_EQ(sqrt_newton(0.0f), 0.0f);
  EXPECT_EQ(sqrt_newton(-4.0f), 0.0f);
  EXPECT_EQ(sqrt_newton(std::numeric_limits<float>::quiet_NaN()), 0.0f);
}

TEST(Fastmath, IsFinite) {
  EXPECT_TRUE(is_finite(0.0f));
  EXPECT_TRUE(is_finite(-3.3e38f));
  EXPECT_FALSE(is_finite(std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(is_finite(-std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(is_finite(std::numeric_limits<float>::quiet_NaN()));
}

// ---- binary angles ----------------------------------------------------------

double bam_rad(uint32_t b) { return b * (2.0 * M_PI / 4294967296.0); }

TEST(FastmathBam, RadToBamAndBackAnyRange) {
  double worst = 0;
  for (int i = -300000; i <= 300000; ++i) {
    float x = static_cast<float>(i) * 3.3e-4f;  // about +-99 rad: both paths
    double ref = std::fmod(static_cast<double>(x), 2.0 * M_PI);
    if (ref < 0) ref += 2.0 * M_PI;
    double d = std::fabs(bam_rad(rad_to_bam(x)) - ref);
    d = std::min(d, 2.0 * M_PI - d);
    worst = std::max(worst, d / std::max(1.0, std::fabs(static_cast<double>(x))));
    float back = bam_to_rad(rad_to_bam(x));
    ASSERT_GE(back, 0.0f);
    ASSERT_LT(back, kTwoPi);
  }
  EXPECT_LT(worst, 2e-7);
  EXPECT_EQ(rad_to_bam(std::numeric_limits<float>::quiet_NaN()), 0u);
  EXPECT_EQ(rad_to_bam(std::numeric_limits<float>::infinity()), 0u);
  EXPECT_EQ(rad_to_bam(kPi), 0x80000000u);
  EXPECT_EQ(bam_to_rad(0xffffffffu) < kTwoPi, true);
  EXPECT_NEAR(bam_to_rad(0x40000000u), M_PI / 2, 1e-6);
}

TEST(FastmathBam, DegToBam) {
  const float degs[] = {0.0f, 90.0f, -90.0f, 270.0f, 360.0f, -360.0f, 45.5f, 2047.0f, 5000.0f, -7200.25f};
  for (float d : degs) {
    double ref = std::fmod(static_cast<double>(d), 360.0);
    if (ref < 0) ref += 360.0;
    double got = deg_to_bam(d) * (360.0 / 4294967296.0);
    double e = std::fabs(got - ref);
    e = std::min(e, 360.0 - e);
    EXPECT_LT(e, 1e-5 * std::max(1.0, std::fabs(static_cast<double>(d)))) << d;
  }
  EXPECT_EQ(deg_to_bam(90.0f), 0x40000000u);
  EXPECT_EQ(deg_to_bam(std::numeric_limits<float>::quiet_NaN()), 0u);
}

TEST(FastmathBam, SinCosQ30Within1e6) {
  double worst = 0;
  for (uint64_t i = 0; i < (1u << 20); ++i) {
    uint32_t b = static_cast<uint32_t>(i << 12) + 977u;
    double ref_s = std::sin(bam_rad(b)), ref_c = std::cos(bam_rad(b));
    worst = std::max(worst, std::fabs(bam_sin_q30(b) / 1073741824.0 - ref_s));
    worst = std::max(worst, std::fabs(bam_cos_q30(b) / 1073741824.0 - ref_c));
  }
  std::printf("bam_sin_q30/bam_cos_q30 max error %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(bam_sin_q30(0), 0);
  EXPECT_NEAR(bam_sin_q30(0x40000000u), 1 << 30, 1200);
  EXPECT_NEAR(bam_sin_q30(0xC0000000u), -(1 << 30), 1200);
}

TEST(FastmathBam, Atan2BamWithin5e5AllQuadrantsAndScales) {
  double worst = 0;
  const float radii[] = {1e-30f, 1e-4f, 1.0f, 3.0f, 1e6f, 1e30f};
  for (float r : radii) {
    for (int i = 0; i < 50000; ++i) {
      double a = -M_PI + (2.0 * M_PI) * (i + 0.5) / 50000.0;
      float x = static_cast<float>(r * std::cos(a)), y = static_cast<float>(r * std::sin(a));
      double ref = std::atan2(static_cast<double>(y), static_cast<double>(x));
      double got = bam_rad(atan2_bam(y, x));
      double d = std::fabs(std::remainder(got - ref, 2.0 * M_PI));
      worst = std::max(worst, d);
    }
  }
  std::printf("atan2_bam max error %.3g rad\n", worst);
  EXPECT_LT(worst, 5e-5);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(atan2_bam(0.0f, 0.0f), 0u);
  EXPECT_EQ(atan2_bam(nan, 1.0f), 0u);
  EXPECT_EQ(atan2_bam(1.0f, inf), 0u);
  EXPECT_EQ(atan2_bam(0.0f, -1.0f), 0x80000000u);
  EXPECT_EQ(atan2_bam(1.0f, 0.0f), 0x40000000u);
  EXPECT_EQ(atan2_bam(-1.0f, 0.0f), 0xC0000000u);
  EXPECT_EQ(atan2_bam(-1e-3f, 1e30f), 0u);  // tiny against huge: along +x
}

TEST(FastmathBam, FiniteBits) {
  EXPECT_TRUE(finite_bits(0.0f));
  EXPECT_TRUE(finite_bits(-3e38f));
  EXPECT_FALSE(finite_bits(std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(finite_bits(std::numeric_limits<float>::quiet_NaN()));
}

}  // namespace
}  // namespace meeso
