#include "params.h"

#include <stddef.h>
#include <string.h>

#include "mlx90393_driver.h"
#include "output_stage.h"

namespace meeso {

// Every default is the contract's (MEESO_PARAMS); this is their one home in
// the firmware: the driver and the output stage start from it too.
Config config_defaults() {
  Config c;
  memset(&c, 0, sizeof c);  // padding too: configs are compared with memcmp in tests
#define MEESO_X(name, type, unit, lo, hi, enums, count, store, field, ro, def_c, def_f, meaning) \
  c.field = def_c;
  MEESO_PARAMS(MEESO_X)
#undef MEESO_X
  return c;
}

namespace {

#define MEESO_X(id, count, ...) const char* const id[count] = {__VA_ARGS__};
MEESO_PARAM_ENUMS(MEESO_X)
#undef MEESO_X

// The output calibration (out.cal_*) is read-only to `set` (the contract's
// readonly): a single point written alone moves the 0 V code (a half-written
// calibration can put volts on the IPMC in OFF). `outcal` writes all four in one change.
const ParamDesc kParams[] = {
#define MEESO_X(name, type, unit, lo, hi, enums, count, store, field, ro, def_c, def_f, meaning) \
  {name, ParamType::type, unit, lo, hi, enums, count, ParamStore::store, offsetof(Config, field), ro, def_f, meaning},
    MEESO_PARAMS(MEESO_X)
#undef MEESO_X
};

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
#define MEESO_X(id, name) \
  case ErrorCode::id:     \
    return name;
    MEESO_ERRORS(MEESO_X)
#undef MEESO_X
  }
  return error_name(ErrorCode::kUnknown);  // not a code: cannot come from the firmware itself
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

void param_format_default(const ParamDesc& d, TextWriter& w) {
  const int32_t i = static_cast<int32_t>(d.def);
  if (d.type == ParamType::kEnum && i >= 0 && i < d.enum_count) {
    w.put(d.enum_names[i]);
  } else {
    format_bound(d, d.def, w);
  }
}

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
