#include "params.h"

#include <stddef.h>
#include <string.h>

#include "mlx90393_driver.h"
#include "output_stage.h"

namespace meeso {

Config config_defaults() {
  Config c;
  memset(&c, 0, sizeof c);  // padding too: configs are compared with memcmp in tests
  c.mode = Mode::kOff;
  c.sensor.address = 0x0C;
  c.sensor.osr = 0;
  c.sensor.dig_filt = 2;
  c.sensor.range_ut = 5000.0f;
  c.cal.offset_x_ut = 0.0f;
  c.cal.offset_y_ut = 0.0f;
  c.cal.w_xx = 0.001f;  // identity / 1000: a ~1 mT field maps to a unit-ish circle
  c.cal.w_xy = 0.0f;
  c.cal.w_yx = 0.0f;
  c.cal.w_yy = 0.001f;
  c.cal.zero_rad = 0.0f;
  c.law.dc_voltage_v = 0.0f;
  c.law.sine_amplitude_v = 3.0f;
  c.law.sine_phase_deg = 0.0f;
  c.law.sine_offset_v = 0.0f;
  c.law.square_amplitude_v = 3.0f;
  c.law.square_phase_deg = 270.0f;  // the paper's chosen phi = 3 pi / 2
  c.law.square_duty = 0.5f;
  c.law.delay_samples = 250;  // the paper's k (a quarter turn at 1 Hz)
  c.law.delay_amplitude_v = 3.0f;
  c.law.delay_axis = 1;
  c.law.delay_invert = 0;
  c.law.latency_ms = 0.0f;
  c.out.cal_code_a = 0;
  c.out.cal_volts_a = -3.0f;
  c.out.cal_code_b = 4095;
  c.out.cal_volts_b = 3.0f;
  c.out.limit_v = 3.0f;
  c.sup.stale_limit_ms = 20;
  c.sup.host_timeout_ms = 0;
  c.tele.decimation = 0;
  return c;
}

namespace {

const char* const kModeNames[] = {"off", "dc", "sine", "square", "delay"};
const char* const kAxisNames[] = {"x", "y"};

#define MEESO_F(name, unit, lo, hi, field) \
  { name, ParamType::kFloat, unit, lo, hi, NULL, 0, ParamStore::kF32, offsetof(Config, field), false }
#define MEESO_I8(name, unit, lo, hi, field) \
  { name, ParamType::kInt, unit, lo, hi, NULL, 0, ParamStore::kU8, offsetof(Config, field), false }
#define MEESO_I16(name, unit, lo, hi, field) \
  { name, ParamType::kInt, unit, lo, hi, NULL, 0, ParamStore::kU16, offsetof(Config, field), false }
// The output calibration is read-only to `set`: a single point written alone
// moves the 0 V code (a half-written calibration can put volts on the IPMC in
// OFF). `outcal` writes all four in one change.
#define MEESO_OUTCAL_F(name, unit, lo, hi, field) \
  { name, ParamType::kFloat, unit, lo, hi, NULL, 0, ParamStore::kF32, offsetof(Config, field), true }
#define MEESO_OUTCAL_I16(name, unit, lo, hi, field) \
  { name, ParamType::kInt, unit, lo, hi, NULL, 0, ParamStore::kU16, offsetof(Config, field), true }

const ParamDesc kParams[] = {
    {"mode", ParamType::kEnum, "-", 0.0f, 4.0f, kModeNames, 5, ParamStore::kMode, offsetof(Config, mode),
     false},
    MEESO_F("dc.voltage_v", "V", -3.0f, 3.0f, law.dc_voltage_v),
    MEESO_F("sine.amplitude_v", "V", 0.0f, 3.0f, law.sine_amplitude_v),
    MEESO_F("sine.phase_deg", "deg", -360.0f, 360.0f, law.sine_phase_deg),
    MEESO_F("sine.offset_v", "V", -3.0f, 3.0f, law.sine_offset_v),
    MEESO_F("square.amplitude_v", "V", 0.0f, 3.0f, law.square_amplitude_v),
    MEESO_F("square.phase_deg", "deg", -360.0f, 360.0f, law.square_phase_deg),
    MEESO_F("square.duty", "-", 0.0f, 1.0f, law.square_duty),
    MEESO_I16("delay.samples", "tick", 1.0f, 2000.0f, law.delay_samples),
    MEESO_F("delay.amplitude_v", "V", 0.0f, 3.0f, law.delay_amplitude_v),
    {"delay.axis", ParamType::kEnum, "-", 0.0f, 1.0f, kAxisNames, 2, ParamStore::kU8,
     offsetof(Config, law.delay_axis), false},
    {"delay.invert", ParamType::kBool, "-", 0.0f, 1.0f, NULL, 0, ParamStore::kU8,
     offsetof(Config, law.delay_invert), false},
    MEESO_F("phase.latency_ms", "ms", 0.0f, 50.0f, law.latency_ms),
    MEESO_F("cal.offset_x_ut", "uT", -100000.0f, 100000.0f, cal.offset_x_ut),
    MEESO_F("cal.offset_y_ut", "uT", -100000.0f, 100000.0f, cal.offset_y_ut),
    MEESO_F("cal.w_xx", "1/uT", -1.0f, 1.0f, cal.w_xx),
    MEESO_F("cal.w_xy", "1/uT", -1.0f, 1.0f, cal.w_xy),
    MEESO_F("cal.w_yx", "1/uT", -1.0f, 1.0f, cal.w_yx),
    MEESO_F("cal.w_yy", "1/uT", -1.0f, 1.0f, cal.w_yy),
    MEESO_F("cal.zero_rad", "rad", -6.2832f, 6.2832f, cal.zero_rad),
    MEESO_OUTCAL_I16("out.cal_code_a", "code", 0.0f, 4095.0f, out.cal_code_a),
    MEESO_OUTCAL_F("out.cal_volts_a", "V", -20.0f, 20.0f, out.cal_volts_a),
    MEESO_OUTCAL_I16("out.cal_code_b", "code", 0.0f, 4095.0f, out.cal_code_b),
    MEESO_OUTCAL_F("out.cal_volts_b", "V", -20.0f, 20.0f, out.cal_volts_b),
    MEESO_F("out.limit_v", "V", 0.0f, 3.0f, out.limit_v),
    MEESO_I8("sensor.address", "-", 12.0f, 31.0f, sensor.address),
    MEESO_I8("sensor.osr", "-", 0.0f, 3.0f, sensor.osr),
    MEESO_I8("sensor.dig_filt", "-", 0.0f, 7.0f, sensor.dig_filt),
    MEESO_F("sensor.range_ut", "uT", 100.0f, 50000.0f, sensor.range_ut),
    MEESO_I16("sup.stale_limit_ms", "ms", 2.0f, 1000.0f, sup.stale_limit_ms),
    MEESO_I16("sup.host_timeout_ms", "ms", 0.0f, 60000.0f, sup.host_timeout_ms),
    {"tele.rate_hz", ParamType::kInt, "Hz", 0.0f, 1000.0f, NULL, 0, ParamStore::kTeleRate,
     offsetof(Config, tele.decimation), false},
};

#undef MEESO_F
#undef MEESO_I8
#undef MEESO_I16
#undef MEESO_OUTCAL_F
#undef MEESO_OUTCAL_I16

const size_t kParamCount = sizeof kParams / sizeof kParams[0];

const uint8_t* field_ptr(const Config& cfg, const ParamDesc& d) {
  return reinterpret_cast<const uint8_t*>(&cfg) + d.offset;
}
uint8_t* field_ptr(Config* cfg, const ParamDesc& d) { return reinterpret_cast<uint8_t*>(cfg) + d.offset; }

bool name_equals(const char* a, const char* b, size_t blen) {
  const size_t alen = strlen(a);
  return alen == blen && memcmp(a, b, blen) == 0;
}

}  // namespace

const char* error_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk: return "OK";
    case ErrorCode::kUnknown: return "E_UNKNOWN";
    case ErrorCode::kArg: return "E_ARG";
    case ErrorCode::kRange: return "E_RANGE";
    case ErrorCode::kBusy: return "E_BUSY";
    case ErrorCode::kFault: return "E_FAULT";
    case ErrorCode::kCrc: return "E_CRC";
    case ErrorCode::kTooLong: return "E_TOOLONG";
    case ErrorCode::kReadonly: return "E_READONLY";
  }
  return "E_UNKNOWN";
}

char param_type_char(ParamType t) {
  switch (t) {
    case ParamType::kFloat: return 'f';
    case ParamType::kInt: return 'i';
    case ParamType::kBool: return 'b';
    case ParamType::kEnum: return 'e';
  }
  return '?';
}

size_t param_count() { return kParamCount; }

const ParamDesc* param_at(size_t index) { return index < kParamCount ? &kParams[index] : NULL; }

int param_find(const char* name, size_t len) {
  for (size_t i = 0; i < kParamCount; ++i) {
    if (name_equals(kParams[i].name, name, len)) return static_cast<int>(i);
  }
  return -1;
}

uint32_t tele_rate_cap_hz(uint32_t link_bytes_per_s) {
  const uint32_t cap = link_bytes_per_s / kTelemetryFrameBytes;
  return cap > 1000u ? 1000u : cap;
}

uint16_t tele_decimation_for(uint32_t rate_hz, uint32_t max_rate_hz) {
  if (rate_hz == 0) return 0;
  if (rate_hz > max_rate_hz) rate_hz = max_rate_hz;
  if (rate_hz == 0) return 0;  // a link that carries not even one frame per second
  uint32_t dec = (1000u + rate_hz / 2u) / rate_hz;  // round(1000 / rate)
  if (dec < 1u) dec = 1u;
  // Rounding may land just above the cap (e.g. cap 600 Hz -> 2 ticks = 500 Hz is
  // fine, but cap 1.4 Hz -> 714 -> rounds to 1 kHz / 714): never exceed it.
  while (1000u / dec > max_rate_hz && dec < 1000u) ++dec;
  return static_cast<uint16_t>(dec);
}

uint32_t tele_rate_for(uint16_t decimation) {
  if (decimation == 0) return 0;
  return (1000u + decimation / 2u) / decimation;
}

int32_t param_get_int(const Config& cfg, const ParamDesc& d) {
  const uint8_t* p = field_ptr(cfg, d);
  switch (d.store) {
    case ParamStore::kF32: {
      float f;
      memcpy(&f, p, sizeof f);
      return static_cast<int32_t>(f);
    }
    case ParamStore::kU8:
      return *p;
    case ParamStore::kU16: {
      uint16_t v;
      memcpy(&v, p, sizeof v);
      return v;
    }
    case ParamStore::kMode:
      return static_cast<int32_t>(cfg.mode);
    case ParamStore::kTeleRate:
      return static_cast<int32_t>(tele_rate_for(cfg.tele.decimation));
  }
  return 0;
}

float param_get_float(const Config& cfg, const ParamDesc& d) {
  if (d.store == ParamStore::kF32) {
    float f;
    memcpy(&f, field_ptr(cfg, d), sizeof f);
    return f;
  }
  return static_cast<float>(param_get_int(cfg, d));
}

void param_format_value(const Config& cfg, const ParamDesc& d, TextWriter& w) {
  switch (d.type) {
    case ParamType::kFloat:
      w.put_float(param_get_float(cfg, d));
      return;
    case ParamType::kEnum: {
      const int32_t i = param_get_int(cfg, d);
      if (i >= 0 && i < d.enum_count) {
        w.put(d.enum_names[i]);
      } else {
        w.put_i32(i);  // cannot happen through the table; show the raw index rather than lie
      }
      return;
    }
    case ParamType::kInt:
    case ParamType::kBool:
      w.put_i32(param_get_int(cfg, d));
      return;
  }
}

static void format_bound(const ParamDesc& d, float v, TextWriter& w) {
  if (d.type == ParamType::kFloat) {
    w.put_float(v);
  } else {
    w.put_i32(static_cast<int32_t>(v));
  }
}

void param_format_min(const ParamDesc& d, TextWriter& w) { format_bound(d, d.min, w); }
void param_format_max(const ParamDesc& d, TextWriter& w) { format_bound(d, d.max, w); }

void param_format_allowed(const ParamDesc& d, TextWriter& w) {
  if (d.type == ParamType::kEnum) {
    for (uint8_t i = 0; i < d.enum_count; ++i) {
      if (i) w.put('|');
      w.put(d.enum_names[i]);
    }
    return;
  }
  if (d.type == ParamType::kBool) {
    w.put("0|1");
    return;
  }
  w.put('[');
  param_format_min(d, w);
  w.put(',');
  param_format_max(d, w);
  w.put(']');
}

ErrorCode param_set_text(Config* cfg, const ParamDesc& d, const char* text, size_t len,
                         const ParamLimits& lim) {
  if (d.readonly) return ErrorCode::kReadonly;
  return param_write_text(cfg, d, text, len, lim);
}

ErrorCode param_write_text(Config* cfg, const ParamDesc& d, const char* text, size_t len,
                           const ParamLimits& lim) {
  uint8_t* p = field_ptr(cfg, d);
  if (d.type == ParamType::kFloat) {
    float f;
    if (!parse_float(text, len, &f)) return ErrorCode::kArg;
    if (!(f >= d.min && f <= d.max)) return ErrorCode::kRange;
    if (f == 0.0f) f = 0.0f;  // -0 reads back as 0: one stored value per number
    memcpy(p, &f, sizeof f);
    return ErrorCode::kOk;
  }
  int32_t v = -1;
  if (d.type == ParamType::kEnum) {
    bool found = false;
    for (uint8_t i = 0; i < d.enum_count; ++i) {
      if (name_equals(d.enum_names[i], text, len)) {
        v = i;
        found = true;
      }
    }
    // The index is accepted too, as `param` reports min/max as indices.
    if (!found && !parse_int(text, len, &v)) return ErrorCode::kRange;
  } else if (!parse_int(text, len, &v)) {
    return ErrorCode::kArg;
  }
  if (v < static_cast<int32_t>(d.min) || v > static_cast<int32_t>(d.max)) return ErrorCode::kRange;
  switch (d.store) {
    case ParamStore::kU8:
      *p = static_cast<uint8_t>(v);
      break;
    case ParamStore::kU16: {
      const uint16_t u = static_cast<uint16_t>(v);
      memcpy(p, &u, sizeof u);
      break;
    }
    case ParamStore::kMode:
      cfg->mode = static_cast<Mode>(v);
      break;
    case ParamStore::kTeleRate:
      cfg->tele.decimation = tele_decimation_for(static_cast<uint32_t>(v), lim.max_tele_rate_hz);
      break;
    case ParamStore::kF32:
      return ErrorCode::kArg;  // no integer parameter is stored as a float
  }
  return ErrorCode::kOk;
}

ConfigIssue config_check(const Config& cfg) {
  if (!Mlx90393Driver::config_valid(cfg.sensor)) return ConfigIssue::kSensorConfig;
  if (!OutputStage::calibration_valid(cfg.out)) return ConfigIssue::kOutputCal;
  return ConfigIssue::kNone;
}

}  // namespace meeso
