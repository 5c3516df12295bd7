// The parameter table: every field of Config under its protocol name, in the
// order of the contract (firmware/contract/contract.toml, expanded from
// MEESO_PARAMS in contract_gen.h). One static const array of descriptors drives
// `params`, `param <i>`, `get`, `set` and the mode commands' key=value
// arguments; the host's offline list and the docs come from the same contract,
// so a name, a range or a default exists once.
//
// Setting works on a caller's *copy* of Config: parse, validate, apply into
// the copy, then check the cross-field rules (config_check) on the copy. Only
// a copy that passed everything is posted to the tick, so a rejected command
// changes nothing.
#ifndef MEESO_CORE_PARAMS_H
#define MEESO_CORE_PARAMS_H

#include <stddef.h>
#include <stdint.h>

#include "config.h"
#include "text_format.h"

namespace meeso {

// ErrorCode (contract_gen.h) by name.
const char* error_name(ErrorCode code);  // "E_RANGE", ...

enum class ParamType : uint8_t { kFloat = 0, kInt = 1, kBool = 2, kEnum = 3 };
char param_type_char(ParamType t);  // 'f', 'i', 'b', 'e'

// How the value is held in Config (the accessor).
enum class ParamStore : uint8_t {
  kF32 = 0,
  kU8 = 1,
  kU16 = 2,
  kMode = 3,      // Config::mode
  kTeleRate = 4,  // tele.rate_hz, held as TelemetryConfig::decimation
};

struct ParamDesc {
  const char* name;
  ParamType type;
  const char* unit;
  float min;  // for enums: 0 and enum_count - 1
  float max;
  const char* const* enum_names;  // enum value names, NULL for other types
  uint8_t enum_count;
  ParamStore store;
  uint16_t offset;  // offsetof(Config, field)
  bool readonly;  // `set` refuses it (E_READONLY); out.cal_* go through `outcal`
  float def;      // the default (enums: the value's index), as config_defaults() sets it
  const char* meaning;  // one line, for `param <i>`
};

size_t param_count();
const ParamDesc* param_at(size_t index);          // NULL past the end
int param_find(const char* name, size_t len);     // index, or -1 if unknown

// Integer view (int, bool, enum index; tele.rate_hz as the applied rate) and float view.
int32_t param_get_int(const Config& cfg, const ParamDesc& d);
float param_get_float(const Config& cfg, const ParamDesc& d);

// The value as the protocol shows it: enum names, 0/1, integers, floats with
// kFloatSigDigits significant digits.
void param_format_value(const Config& cfg, const ParamDesc& d, TextWriter& w);
void param_format_min(const ParamDesc& d, TextWriter& w);  // enum: 0 (first index)
void param_format_max(const ParamDesc& d, TextWriter& w);
void param_format_default(const ParamDesc& d, TextWriter& w);  // as a value (enums: the name)
// "[0,3]" for numbers, "off|dc|sine|square|delay" for enums, "0|1" for booleans.
void param_format_allowed(const ParamDesc& d, TextWriter& w);

struct ParamLimits {
  // Highest telemetry rate the link carries (frames per second); tele.rate_hz is
  // capped to it (reported as the applied value), not rejected.
  uint32_t max_tele_rate_hz;
};

// Frames/s a link of link_bytes_per_s carries at ~kTelemetryFrameBytes per frame.
static const uint32_t kTelemetryFrameBytes = 80;
uint32_t tele_rate_cap_hz(uint32_t link_bytes_per_s);

// Telemetry decimation for a requested rate (rate 0 = off), the rate it gives.
uint16_t tele_decimation_for(uint32_t rate_hz, uint32_t max_rate_hz);
uint32_t tele_rate_for(uint16_t decimation);

// Parse text for d and apply it into *cfg. kArg: not a number / unknown enum
// name (for enums the caller may prefer kRange); kRange: outside [min, max];
// kReadonly. *cfg is untouched on any error.
ErrorCode param_set_text(Config* cfg, const ParamDesc& d, const char* text, size_t len,
                         const ParamLimits& lim);
// The same without the read-only check: for the command that owns read-only
// parameters (`outcal` writes out.cal_*, all four in one change).
ErrorCode param_write_text(Config* cfg, const ParamDesc& d, const char* text, size_t len,
                           const ParamLimits& lim);

// Cross-field rules, checked on the full candidate config.
enum class ConfigIssue : uint8_t {
  kNone = 0,
  kSensorConfig = 1,  // illegal (OSR, DIG_FILT) pair or a range the driver cannot cover
  kOutputCal = 2,     // degenerate output calibration
};
ConfigIssue config_check(const Config& cfg);

}  // namespace meeso

#endif  // MEESO_CORE_PARAMS_H
