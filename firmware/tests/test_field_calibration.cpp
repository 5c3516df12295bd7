// Field calibration: the whitening from moments turns a rotating field's
// ellipse into a circle whose angle is the magnet angle (checked against the
// true angle that generated the field, not against the code's own output).
#include <gtest/gtest.h>

// The references are double (libm); mixing them with the float results is the point.
#pragma GCC diagnostic ignored "-Wdouble-promotion"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "field_calibration.h"
#include "fastmath.h"

namespace meeso {
namespace {

struct Ellipse {
  double cx, cy;              // background field, uT
  double m00, m01, m10, m11;  // B - c = M u(theta)
  void field(double theta, float* bx, float* by) const {
    double c = std::cos(theta), s = std::sin(theta);
    *bx = static_cast<float>(cx + m00 * c + m01 * s);
    *by = static_cast<float>(cy + m10 * c + m11 * s);
  }
  double det() const { return m00 * m11 - m01 * m10; }
};

// Small deterministic PRNG (splitmix64) for the randomized cases.
struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * (next() >> 11) * (1.0 / 9007199254740992.0); }
};

CalConfig identity_cal() {
  CalConfig c;
  c.offset_x_ut = c.offset_y_ut = 0.0f;
  c.w_xx = c.w_yy = 1.0f;
  c.w_xy = c.w_yx = 0.0f;
  c.zero_rad = 0.0f;
  return c;
}

double circ_err(double a, double b) {
  double d = std::fmod(a - b, 2.0 * M_PI);
  if (d > M_PI) d -= 2.0 * M_PI;
  if (d < -M_PI) d += 2.0 * M_PI;
  return std::fabs(d);
}

CalConfig calibrate(const Ellipse& e, int samples_per_turn, int turns, bool* ok) {
  CalMoments m;
  for (int i = 0; i < samples_per_turn * turns; ++i) {
    float bx, by;
    e.field(2.0 * M_PI * i / samples_per_turn, &bx, &by);
    m.add(bx, by);
  }
  CalConfig cal = identity_cal();
  *ok = calibration_from_moments(m, e.det() < 0.0, &cal);
  float bx0, by0;
  e.field(0.0, &bx0, &by0);
  cal.zero_rad = zero_rad_for(cal, bx0, by0, 0.0f);
  return cal;
}

TEST(FieldCalibration, IdentityCalibrationGivesFieldDirection) {
  CalConfig c = identity_cal();
  EXPECT_NEAR(field_angle_rad(c, 10.0f, 0.0f), 0.0, 1e-6);
  EXPECT_NEAR(field_angle_rad(c, 0.0f, 10.0f), M_PI / 2, 2e-5);
  EXPECT_NEAR(field_angle_rad(c, -10.0f, 0.0f), M_PI, 2e-5);
  EXPECT_NEAR(field_angle_rad(c, 0.0f, -10.0f), 3 * M_PI / 2, 2e-5);
  c.zero_rad = 1.0f;
  EXPECT_NEAR(field_angle_rad(c, 0.0f, -10.0f), 3 * M_PI / 2 + 1.0, 2e-5);
  c.zero_rad = -1.0f;
  EXPECT_NEAR(field_angle_rad(c, 10.0f, 0.0f), 2 * M_PI - 1.0, 2e-5);
}

TEST(FieldCalibration, OffsetIsSubtractedBeforeW) {
  CalConfig c = identity_cal();
  c.offset_x_ut = 50.0f;
  c.offset_y_ut = -20.0f;
  EXPECT_NEAR(field_angle_rad(c, 50.0f, -10.0f), M_PI / 2, 2e-5);
  EXPECT_NEAR(field_angle_rad(c, 40.0f, -20.0f), M_PI, 2e-5);
}

TEST(FieldCalibration, RandomEllipsesBecomeTheMagnetAngle) {
  Rng rng{12345};
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    Ellipse e;
    e.cx = rng.uniform(-500, 500);
    e.cy = rng.uniform(-500, 500);
    do {
      e.m00 = rng.uniform(-800, 800);
      e.m01 = rng.uniform(-800, 800);
      e.m10 = rng.uniform(-800, 800);
      e.m11 = rng.uniform(-800, 800);
    } while (std::fabs(e.det()) < 0.1 * (e.m00 * e.m00 + e.m01 * e.m01 + e.m10 * e.m10 + e.m11 * e.m11));
    bool ok = false;
    CalConfig cal = calibrate(e, 500, 3, &ok);
    ASSERT_TRUE(ok) << trial;
    EXPECT_NEAR(cal.offset_x_ut, e.cx, 1e-3 * (1 + std::fabs(e.cx)));
    EXPECT_NEAR(cal.offset_y_ut, e.cy, 1e-3 * (1 + std::fabs(e.cy)));
    for (int k = 0; k < 100; ++k) {
      double theta = rng.uniform(0, 2 * M_PI);
      float bx, by;
      e.field(theta, &bx, &by);
      worst = std::max(worst, circ_err(field_angle_rad(cal, bx, by), theta));
    }
  }
  std::printf("calibrated angle max error over 200 random ellipses: %.3g rad\n", worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(FieldCalibration, WhitenedEllipseIsUnitCircle) {
  Ellipse e{30, -40, 300, 120, -50, 180};
  bool ok = false;
  CalConfig cal = calibrate(e, 360, 2, &ok);
  ASSERT_TRUE(ok);
  for (int i = 0; i < 360; ++i) {
    float bx, by;
    e.field(2 * M_PI * i / 360.0, &bx, &by);
    double dx = bx - cal.offset_x_ut, dy = by - cal.offset_y_ut;
    double vx = cal.w_xx * dx + cal.w_xy * dy;
    double vy = cal.w_yx * dx + cal.w_yy * dy;
    EXPECT_NEAR(std::hypot(vx, vy), 1.0, 1e-3);
  }
}

// Eq. 1: a dipole turning in the x-z plane seen at a point of that plane. The
// field's in-plane part turns against the magnet (M = 3 r r^T - I has det < 0),
// so the calibration must mirror; without it the angle runs backwards.
TEST(FieldCalibration, DipoleFieldNeedsMirrorAndThenTracksTheMagnet) {
  const double rx = 0.02, rz = -0.06;  // sensor below and beside the magnet, m
  const double r = std::hypot(rx, rz), ux = rx / r, uz = rz / r;
  const double k = 1e-7 * 1.0 / (r * r * r) * 1e6;  // mu0/4pi * m / r^3, in uT for m = 1 A m^2
  Ellipse e;
  e.cx = 20;
  e.cy = -35;
  // B = k (3 (m.u) u - m), m = (cos, sin) in (x, z); sensor X = x, sensor Y = z.
  e.m00 = k * (3 * ux * ux - 1);
  e.m01 = k * (3 * ux * uz);
  e.m10 = k * (3 * uz * ux);
  e.m11 = k * (3 * uz * uz - 1);
  ASSERT_LT(e.det(), 0.0);
  bool ok = false;
  CalConfig cal = calibrate(e, 720, 2, &ok);
  ASSERT_TRUE(ok);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    double th = 2 * M_PI * i / 1000.0;
    float bx, by;
    e.field(th, &bx, &by);
    worst = std::max(worst, circ_err(field_angle_rad(cal, bx, by), th));
  }
  EXPECT_LT(worst, 1e-3);

  CalMoments m;
  for (int i = 0; i < 720; ++i) {
    float bx, by;
    e.field(2 * M_PI * i / 720, &bx, &by);
    m.add(bx, by);
  }
  CalConfig plain = identity_cal();
  ASSERT_TRUE(calibration_from_moments(m, false, &plain));
  float b0x, b0y, b1x, b1y;
  e.field(0.0, &b0x, &b0y);
  e.field(0.1, &b1x, &b1y);
  double step = std::remainder(field_angle_rad(plain, b1x, b1y) - field_angle_rad(plain, b0x, b0y), 2 * M_PI);
  EXPECT_NEAR(step, -0.1, 0.01);
}

TEST(FieldCalibration, RejectsDegenerateMomentsAndLeavesCalUnchanged) {
  CalConfig cal = identity_cal();
  cal.zero_rad = 0.5f;
  const CalConfig before = cal;
  EXPECT_FALSE(calibration_from_moments(0, 0, 0, 0, 0, false, &cal));          // no rotation
  EXPECT_FALSE(calibration_from_moments(0, 0, 100, 100, 100, false, &cal));    // a line
  EXPECT_FALSE(calibration_from_moments(0, 0, -1, 0, 1, false, &cal));         // not PSD
  EXPECT_FALSE(calibration_from_moments(0, 0, 1e4f, 0, 1e-3f, false, &cal));   // nearly flat
  EXPECT_FALSE(calibration_from_moments(NAN, 0, 1, 0, 1, false, &cal));
  EXPECT_FALSE(calibration_from_moments(0, 0, INFINITY, 0, 1, false, &cal));
  EXPECT_FALSE(calibration_from_moments(0, 0, 1, 0, 1, false, nullptr));
  CalMoments few;
  few.add(1, 2);
  few.add(3, 4);
  EXPECT_FALSE(calibration_from_moments(few, false, &cal));
  EXPECT_EQ(0, std::memcmp(&before, &cal, sizeof(cal)));
}

TEST(FieldCalibration, MomentsWithLargeBackgroundStayAccurate) {
  CalMoments m;
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    double th = 2 * M_PI * i / 500.0;
    m.add(static_cast<float>(40000 + 300 * std::cos(th)), static_cast<float>(-25000 + 200 * std::sin(th)));
  }
  EXPECT_NEAR(m.mean_x(), 40000, 0.05);
  EXPECT_NEAR(m.mean_y(), -25000, 0.05);
  EXPECT_NEAR(m.cov_xx(), 300.0 * 300.0 / 2, 45.0);
  EXPECT_NEAR(m.cov_yy(), 200.0 * 200.0 / 2, 20.0);
  EXPECT_NEAR(m.cov_xy(), 0.0, 20.0);
  EXPECT_EQ(m.count(), static_cast<uint32_t>(n));
}

}  // namespace
}  // namespace meeso
