// Number parsing/formatting. Expected strings are the exact decimal roundings
// of the float values, checked against Python ('%.4f' % f, '%.7g' % f on
// struct-rounded floats), not against this code's own output.
#include <gtest/gtest.h>

#include <string.h>

#include <string>

#include "text_format.h"

namespace {

using meeso::TextWriter;

std::string fixed(float v, unsigned places) {
  char buf[64];
  TextWriter w(buf, sizeof buf);
  w.put_fixed(v, places);
  return std::string(w.data(), w.size());
}

std::string flt(float v) {
  char buf[64];
  TextWriter w(buf, sizeof buf);
  w.put_float(v);
  return std::string(w.data(), w.size());
}

bool pf(const char* s, float* out) { return meeso::parse_float(s, strlen(s), out); }
bool pi(const char* s, int32_t* out) { return meeso::parse_int(s, strlen(s), out); }

TEST(TextFormat, FixedIsExactlyRounded) {
  EXPECT_EQ("0.1000", fixed(0.1f, 4));
  EXPECT_EQ("-812.5", fixed(-812.45f, 1));  // the float is -812.450012..., so .5
  EXPECT_EQ("3.1416", fixed(3.14159265f, 4));
  EXPECT_EQ("6.2832", fixed(6.2832f, 4));
  EXPECT_EQ("0.0010", fixed(0.001f, 4));
  EXPECT_EQ("100000.0000", fixed(100000.0f, 4));
  EXPECT_EQ("123456792.0", fixed(123456789.0f, 1));
  EXPECT_EQ("4095", fixed(4095.0f, 0));
}

TEST(TextFormat, FixedHalfwayCasesRoundToEven) {
  EXPECT_EQ("0.12", fixed(0.125f, 2));  // exactly representable halves
  EXPECT_EQ("0.38", fixed(0.375f, 2));
  EXPECT_EQ("2", fixed(2.5f, 0));
  EXPECT_EQ("4", fixed(3.5f, 0));
}

TEST(TextFormat, FixedNeverPrintsMinusZero) {
  EXPECT_EQ("0.0000", fixed(-0.00001f, 4));
  EXPECT_EQ("0.0", fixed(-0.0f, 1));
  EXPECT_EQ("-0.0001", fixed(-0.0001f, 4));
}

TEST(TextFormat, SpecialValues) {
  const float inf = 1e38f * 10.0f;
  EXPECT_EQ("nan", fixed(inf - inf, 3));
  EXPECT_EQ("inf", fixed(inf, 3));
  EXPECT_EQ("-inf", flt(-inf));
}

TEST(TextFormat, FloatSevenSignificantDigits) {
  EXPECT_EQ("0.1", flt(0.1f));
  EXPECT_EQ("0.3", flt(0.30000001f));
  EXPECT_EQ("2.5", flt(2.5f));
  EXPECT_EQ("-812.45", flt(-812.45f));
  EXPECT_EQ("3.141593", flt(3.14159265f));
  EXPECT_EQ("0.001", flt(0.001f));
  EXPECT_EQ("0.00001234567", flt(1.234567e-5f));
  EXPECT_EQ("100000", flt(100000.0f));
  EXPECT_EQ("-360", flt(-360.0f));
  EXPECT_EQ("123456800", flt(123456789.0f));  // 1.234568e+08
  EXPECT_EQ("1e20", flt(1e20f));
  EXPECT_EQ("5e-10", flt(5e-10f));
  EXPECT_EQ("0", flt(0.0f));
  EXPECT_EQ("0", flt(-0.0f));
  EXPECT_EQ("9999999", flt(9999999.0f));
  EXPECT_EQ("10000000", flt(9999999.5f));  // rounds up into the next decade
}

TEST(TextFormat, ParseFloatAccepts) {
  float f = 0.0f;
  ASSERT_TRUE(pf("2.5", &f));
  EXPECT_EQ(2.5f, f);
  ASSERT_TRUE(pf("-0.1", &f));
  EXPECT_EQ(-0.1f, f);  // one correctly rounded division: the same float as the literal
  ASSERT_TRUE(pf("+3", &f));
  EXPECT_EQ(3.0f, f);
  ASSERT_TRUE(pf(".5", &f));
  EXPECT_EQ(0.5f, f);
  ASSERT_TRUE(pf("5.", &f));
  EXPECT_EQ(5.0f, f);
  ASSERT_TRUE(pf("1e-3", &f));
  EXPECT_EQ(0.001f, f);
  ASSERT_TRUE(pf("1.5E2", &f));
  EXPECT_EQ(150.0f, f);
  ASSERT_TRUE(pf("0.00000000000000000000000000000000000000000001", &f));
  EXPECT_GE(f, 0.0f);
  ASSERT_TRUE(pf("3.14159", &f));
  EXPECT_EQ(3.14159f, f);
  ASSERT_TRUE(pf("-812.45", &f));
  EXPECT_EQ(-812.45f, f);
}

TEST(TextFormat, ParseFloatRejects) {
  float f = 42.0f;
  const char* bad[] = {"", "-", "+", ".", "abc", "1.2.3", "1e", "1e+", "nan", "inf", "1,5", "2.5V",
                       " 2", "2 ", "0x10", "1e99", "--1", "e5"};
  for (const char* s : bad) {
    EXPECT_FALSE(pf(s, &f)) << s;
    EXPECT_EQ(42.0f, f) << "untouched on failure: " << s;
  }
}

TEST(TextFormat, ParseInt) {
  int32_t v = 0;
  ASSERT_TRUE(pi("250", &v));
  EXPECT_EQ(250, v);
  ASSERT_TRUE(pi("-7", &v));
  EXPECT_EQ(-7, v);
  ASSERT_TRUE(pi("0x0C", &v));
  EXPECT_EQ(12, v);
  ASSERT_TRUE(pi("2147483647", &v));
  EXPECT_EQ(2147483647, v);
  ASSERT_TRUE(pi("-2147483648", &v));
  EXPECT_EQ(INT32_MIN, v);
  v = 5;
  const char* bad[] = {"", "2147483648", "-2147483649", "12a", "1.0", "0x", "99999999999999999999", "+"};
  for (const char* s : bad) {
    EXPECT_FALSE(pi(s, &v)) << s;
    EXPECT_EQ(5, v);
  }
}

TEST(TextFormat, ParseHex16) {
  uint16_t v = 0;
  ASSERT_TRUE(meeso::parse_hex16("29b1", 4, &v));
  EXPECT_EQ(0x29B1, v);
  ASSERT_TRUE(meeso::parse_hex16("FFFF", 4, &v));
  EXPECT_EQ(0xFFFF, v);
  EXPECT_FALSE(meeso::parse_hex16("29B", 3, &v));
  EXPECT_FALSE(meeso::parse_hex16("29B1A", 5, &v));
  EXPECT_FALSE(meeso::parse_hex16("29G1", 4, &v));
}

TEST(TextFormat, RoundTripOfPrintedParameterValuesIsClose) {
  // Every value printed with 7 significant digits parses back within the
  // printing's half-unit: the host re-sending an applied value changes nothing
  // that matters.
  const float values[] = {0.001f, 1.0f / 812.0f, -3.0f, 2.9999f, 270.0f, 6.2831f, 0.3333333f, 49999.9f};
  for (float v : values) {
    const std::string s = flt(v);
    float back = 0.0f;
    ASSERT_TRUE(pf(s.c_str(), &back)) << s;
    const float tol = (v < 0 ? -v : v) * 6e-7f;
    EXPECT_NEAR(v, back, tol) << s;
  }
}

TEST(TextFormat, WriterStopsAtCapacity) {
  char buf[6];
  TextWriter w(buf, sizeof buf);
  w.put("abc");
  EXPECT_FALSE(w.overflow());
  w.put("def");
  EXPECT_TRUE(w.overflow());
  EXPECT_EQ(5u, w.size());
  EXPECT_EQ(std::string("abcde"), std::string(buf));
  w.put('x');
  EXPECT_EQ(5u, w.size());
}

TEST(TextFormat, HexAndInts) {
  char buf[64];
  TextWriter w(buf, sizeof buf);
  w.put_hex(0x29B1, 4);
  w.put(' ');
  w.put_hex(0x4, 1);
  w.put(' ');
  w.put_hex(0xC, 8);
  w.put(' ');
  w.put_i32(-2147483647 - 1);
  w.put(' ');
  w.put_u32(4294967295u);
  EXPECT_EQ(std::string("29B1 4 0000000C -2147483648 4294967295"), std::string(w.data()));
}

}  // namespace
