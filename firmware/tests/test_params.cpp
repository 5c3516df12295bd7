// The parameter table against docs/protocol.md (names, order, types, ranges,
// defaults are restated here from the doc, not read from the table).
#include <gtest/gtest.h>

#include <string.h>

#include <string>

#include "params.h"

namespace {

using namespace meeso;

struct Row {
  const char* name;
  char type;
  const char* unit;
  float min;
  float max;
  const char* def;  // default as the doc writes it (after formatting)
};

// docs/protocol.md, "Parameters".
const Row kDoc[] = {
    {"mode", 'e', "-", 0, 5, "off"},
    {"dc.voltage_v", 'f', "V", -3, 3, "0"},
    {"sine.amplitude_v", 'f', "V", 0, 3, "3"},
    {"sine.phase_deg", 'f', "deg", -360, 360, "0"},
    {"sine.offset_v", 'f', "V", -3, 3, "0"},
    {"square.amplitude_v", 'f', "V", 0, 3, "3"},
    {"square.phase_deg", 'f', "deg", -360, 360, "270"},
    {"square.duty", 'f', "-", 0, 1, "0.5"},
    {"delay.samples", 'i', "tick", 1, 2000, "250"},
    {"delay.amplitude_v", 'f', "V", 0, 3, "3"},
    {"delay.axis", 'e', "-", 0, 1, "y"},
    {"delay.invert", 'b', "-", 0, 1, "0"},
    {"phase.latency_ms", 'f', "ms", 0, 50, "0"},
    {"cal.offset_x_ut", 'f', "uT", -100000, 100000, "0"},
    {"cal.offset_y_ut", 'f', "uT", -100000, 100000, "0"},
    {"cal.w_xx", 'f', "1/uT", -1, 1, "0.001"},
    {"cal.w_xy", 'f', "1/uT", -1, 1, "0"},
    {"cal.w_yx", 'f', "1/uT", -1, 1, "0"},
    {"cal.w_yy", 'f', "1/uT", -1, 1, "0.001"},
    {"cal.zero_rad", 'f', "rad", -6.2832f, 6.2832f, "0"},
    {"out.cal_code_a", 'i', "code", 0, 4095, "0"},
    {"out.cal_volts_a", 'f', "V", -20, 20, "-3"},
    {"out.cal_code_b", 'i', "code", 0, 4095, "4095"},
    {"out.cal_volts_b", 'f', "V", -20, 20, "3"},
    {"out.limit_v", 'f', "V", 0, 3, "3"},
    {"sensor.address", 'i', "-", 12, 31, "12"},
    {"sensor.osr", 'i', "-", 0, 3, "0"},
    {"sensor.dig_filt", 'i', "-", 0, 7, "2"},
    {"sensor.range_ut", 'f', "uT", 100, 50000, "5000"},
    {"sup.stale_limit_ms", 'i', "ms", 2, 1000, "20"},
    {"sup.host_timeout_ms", 'i', "ms", 0, 60000, "0"},
    {"tele.rate_hz", 'i', "Hz", 0, 1000, "0"},
    {"table.phase_deg", 'f', "deg", -360, 360, "0"},
    {"term.echo", 'b', "-", 0, 1, "0"},
};
const size_t kDocCount = sizeof kDoc / sizeof kDoc[0];

const ParamLimits kNoCap = {1000};

std::string value_of(const Config& c, const char* name) {
  const int i = param_find(name, strlen(name));
  EXPECT_GE(i, 0) << name;
  if (i < 0) return "";
  char buf[64];
  TextWriter w(buf, sizeof buf);
  param_format_value(c, *param_at(static_cast<size_t>(i)), w);
  return std::string(w.data(), w.size());
}

ErrorCode set(Config* c, const char* name, const char* value, ParamLimits lim = kNoCap) {
  const int i = param_find(name, strlen(name));
  EXPECT_GE(i, 0) << name;
  return param_set_text(c, *param_at(static_cast<size_t>(i)), value, strlen(value), lim);
}

TEST(Params, TableMatchesTheDocInOrder) {
  ASSERT_EQ(kDocCount, param_count());
  for (size_t i = 0; i < kDocCount; ++i) {
    const ParamDesc* d = param_at(i);
    ASSERT_NE(nullptr, d);
    EXPECT_STREQ(kDoc[i].name, d->name) << i;
    EXPECT_EQ(kDoc[i].type, param_type_char(d->type)) << d->name;
    EXPECT_STREQ(kDoc[i].unit, d->unit) << d->name;
    EXPECT_EQ(kDoc[i].min, d->min) << d->name;
    EXPECT_EQ(kDoc[i].max, d->max) << d->name;
    EXPECT_EQ(static_cast<int>(i), param_find(d->name, strlen(d->name)));
  }
  EXPECT_EQ(nullptr, param_at(kDocCount));
}

TEST(Params, DefaultsMatchTheDoc) {
  const Config c = config_defaults();
  for (size_t i = 0; i < kDocCount; ++i) EXPECT_EQ(kDoc[i].def, value_of(c, kDoc[i].name)) << kDoc[i].name;
}

TEST(Params, DefaultsPassTheCrossChecks) { EXPECT_EQ(ConfigIssue::kNone, config_check(config_defaults())); }

TEST(Params, UnknownNames) {
  EXPECT_EQ(-1, param_find("sine.amplitude", 14));
  EXPECT_EQ(-1, param_find("", 0));
  EXPECT_EQ(-1, param_find("MODE", 4));  // case-sensitive
  EXPECT_EQ(-1, param_find("sine.amplitude_vv", 17));
}

TEST(Params, SetAppliesAndReadsBack) {
  Config c = config_defaults();
  EXPECT_EQ(ErrorCode::kOk, set(&c, "sine.amplitude_v", "2.5"));
  EXPECT_EQ(2.5f, c.law.sine_amplitude_v);
  EXPECT_EQ(ErrorCode::kOk, set(&c, "delay.samples", "1000"));
  EXPECT_EQ(1000, c.law.delay_samples);
  EXPECT_EQ(ErrorCode::kOk, set(&c, "delay.axis", "x"));
  EXPECT_EQ(0, c.law.delay_axis);
  EXPECT_EQ("x", value_of(c, "delay.axis"));
  EXPECT_EQ(ErrorCode::kOk, set(&c, "delay.invert", "1"));
  EXPECT_EQ(1, c.law.delay_invert);
  EXPECT_EQ(ErrorCode::kOk, set(&c, "mode", "square"));
  EXPECT_EQ(Mode::kSquare, c.mode);
  EXPECT_EQ(ErrorCode::kOk, set(&c, "mode", "4"));  // index form, as `param` reports min/max
  EXPECT_EQ(Mode::kDelay, c.mode);
  EXPECT_EQ(ErrorCode::kOk, set(&c, "sensor.address", "0x18"));
  EXPECT_EQ(0x18, c.sensor.address);
  EXPECT_EQ(ErrorCode::kOk, set(&c, "cal.w_xy", "-1.5e-4"));
  EXPECT_EQ(-1.5e-4f, c.cal.w_xy);
}

TEST(Params, BoundsAreInclusive) {
  Config c = config_defaults();
  EXPECT_EQ(ErrorCode::kOk, set(&c, "dc.voltage_v", "-3"));
  EXPECT_EQ(ErrorCode::kOk, set(&c, "dc.voltage_v", "3"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "dc.voltage_v", "3.0001"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "dc.voltage_v", "-3.0001"));
  EXPECT_EQ(ErrorCode::kOk, set(&c, "delay.samples", "2000"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "delay.samples", "2001"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "delay.samples", "0"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "sensor.address", "11"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "tele.rate_hz", "1001"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "tele.rate_hz", "-1"));
}

TEST(Params, RejectionChangesNothing) {
  const Config before = config_defaults();
  Config c = before;
  const char* const cases[][2] = {
      {"sine.amplitude_v", "5"},   {"sine.amplitude_v", "abc"}, {"sine.amplitude_v", ""},
      {"delay.samples", "2.5"},    {"delay.samples", "99999"},  {"delay.axis", "z"},
      {"delay.invert", "2"},       {"mode", "fast"},            {"mode", "9"},
      {"cal.w_xx", "1e9"},         {"out.limit_v", "3.5"},      {"out.limit_v", "-0.1"},
      {"sensor.range_ut", "1e30"}, {"dc.voltage_v", "nan"},     {"dc.voltage_v", "inf"},
  };
  for (const auto& kv : cases) {
    EXPECT_NE(ErrorCode::kOk, set(&c, kv[0], kv[1])) << kv[0] << "=" << kv[1];
    EXPECT_EQ(0, memcmp(&before, &c, sizeof c)) << kv[0] << "=" << kv[1];
  }
}

TEST(Params, ErrorKinds) {
  Config c = config_defaults();
  EXPECT_EQ(ErrorCode::kArg, set(&c, "sine.amplitude_v", "2,5"));
  EXPECT_EQ(ErrorCode::kArg, set(&c, "delay.samples", "ten"));
  EXPECT_EQ(ErrorCode::kRange, set(&c, "delay.axis", "z"));  // a name outside the enum is a range error
  EXPECT_EQ(ErrorCode::kRange, set(&c, "sine.phase_deg", "361"));
}

TEST(Params, TelemetryRateQuantisesToWholeTicks) {
  Config c = config_defaults();
  // 1000 / round(1000 / rate): docs/protocol.md, Telemetry.
  struct {
    const char* asked;
    const char* applied;
  } cases[] = {{"1000", "1000"}, {"600", "500"}, {"300", "333"}, {"250", "250"},
               {"1", "1"},       {"0", "0"},     {"700", "1000"}, {"7", "7"}};
  for (const auto& k : cases) {
    ASSERT_EQ(ErrorCode::kOk, set(&c, "tele.rate_hz", k.asked));
    EXPECT_EQ(k.applied, value_of(c, "tele.rate_hz")) << k.asked;
  }
}

TEST(Params, TelemetryRateIsCappedByTheLink) {
  Config c = config_defaults();
  // 115200 baud ~ 11520 B/s, 80-byte frames -> at most 144 frames/s.
  const ParamLimits uart = {tele_rate_cap_hz(11520)};
  EXPECT_EQ(144u, uart.max_tele_rate_hz);
  ASSERT_EQ(ErrorCode::kOk, set(&c, "tele.rate_hz", "1000", uart));
  const int32_t applied = param_get_int(c, *param_at(static_cast<size_t>(param_find("tele.rate_hz", 12))));
  EXPECT_LE(applied, 144);
  EXPECT_GE(applied, 100);
  EXPECT_EQ(1000u, tele_rate_cap_hz(10000000u));
}

TEST(Params, IllegalOsrDigFiltPairsAreCrossFieldErrors) {
  // (0,0), (0,1), (1,0) are illegal (docs/reference/mlx90393.md §7); (0,2), (1,1) are fine.
  const int pairs[][3] = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 2, 1}, {1, 1, 1}, {3, 7, 1}};
  for (const auto& p : pairs) {
    Config c = config_defaults();
    c.sensor.osr = static_cast<uint8_t>(p[0]);
    c.sensor.dig_filt = static_cast<uint8_t>(p[1]);
    EXPECT_EQ(p[2] ? ConfigIssue::kNone : ConfigIssue::kSensorConfig, config_check(c))
        << "osr " << p[0] << " dig_filt " << p[1];
  }
}

TEST(Params, DegenerateOutputCalibrationIsACrossFieldError) {
  Config c = config_defaults();
  c.out.cal_code_b = c.out.cal_code_a;
  EXPECT_EQ(ConfigIssue::kOutputCal, config_check(c));
  c = config_defaults();
  c.out.cal_volts_b = c.out.cal_volts_a + 0.0001f;  // 0.1 mV over 4095 codes: far below 0.1 mV/code
  EXPECT_EQ(ConfigIssue::kOutputCal, config_check(c));
  c = config_defaults();
  c.out.cal_volts_a = 3.0f;  // inverted stage: still a valid calibration
  c.out.cal_volts_b = -3.0f;
  EXPECT_EQ(ConfigIssue::kNone, config_check(c));
}

TEST(Params, AllowedRangeText) {
  char buf[64];
  TextWriter w(buf, sizeof buf);
  param_format_allowed(*param_at(static_cast<size_t>(param_find("sine.amplitude_v", 16))), w);
  EXPECT_STREQ("[0,3]", buf);
  TextWriter w2(buf, sizeof buf);
  param_format_allowed(*param_at(0), w2);
  EXPECT_STREQ("off|dc|sine|square|delay|table", buf);
  TextWriter w3(buf, sizeof buf);
  param_format_allowed(*param_at(static_cast<size_t>(param_find("cal.zero_rad", 12))), w3);
  EXPECT_STREQ("[-6.2832,6.2832]", buf);
}

TEST(Params, NegativeZeroIsStoredAsZero) {
  Config c = config_defaults();
  ASSERT_EQ(ErrorCode::kOk, set(&c, "dc.voltage_v", "-0"));
  EXPECT_EQ("0", value_of(c, "dc.voltage_v"));
  const Config d = config_defaults();
  EXPECT_EQ(0, memcmp(&c, &d, sizeof c));
}

}  // namespace
