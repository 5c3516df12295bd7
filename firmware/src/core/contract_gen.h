// GENERATED from firmware/contract/contract.toml by firmware/contract/generate.py: do not edit; run `make generate`.
//
// The contract's enums, the firmware's Config (one member per parameter) and
// X-macro lists of the modes, lock states, fault bits, error codes, telemetry
// fields and parameters. The hand-written code expands the lists where it needs
// them (params.cpp: the parameter table; protocol.cpp: the mode commands, lock
// and error names; telemetry.cpp: the frame), so each fact exists once.
#ifndef MEESO_CORE_CONTRACT_GEN_H
#define MEESO_CORE_CONTRACT_GEN_H

#include <stdint.h>

namespace meeso {

static const unsigned kProtocolVersion = 1u;
static const uint32_t kTickUs = 1000u;  // the control tick
static const float kHardLimitV = 3.0f;
static const uint16_t kDelayMaxSamples = 2000;
static const uint8_t kTableMaxPoints = 64;
static const int16_t kTableLimitMv = 3000;
// The output read-back divider and ADC ([loopback]; docs/firmware.md, output self-test).
static const float kLoopbackRInOhm = 100000.0f;
static const float kLoopbackRUpOhm = 24000.0f;
static const float kLoopbackRDownOhm = 30000.0f;
static const float kLoopbackAdcRefV = 3.3f;
static const uint32_t kLoopbackAdcCounts = 4096u;
static const uint32_t kLoopbackBlockTicks = 64u;

enum class Mode : uint8_t {
  kOff = 0,  // 0 V, amplifier disabled
  kDc = 1,  // constant volts `dc.voltage_v`
  kSine = 2,  // Eq. 10 on the magnet angle
  kSquare = 3,  // Eq. 11 on the magnet angle
  kDelay = 4,  // the paper's Eq. 13 on one sensor axis
  kTable = 5,  // the uploaded table on the magnet angle, V = table(theta + phi)
};
static const uint8_t kModeCount = 6;

enum class LockState : uint8_t {
  kNone = 0,  // no estimate: no samples yet, or they stopped (sensor fault)
  kAcquiring = 1,  // samples arrive; not yet enough of them, or the residual is too large
  kLocked = 2,  // angle and rate tracked with a small residual; SINE and SQUARE drive only now
};
static const uint8_t kLockStateCount = 3;

// Fault bits, reported in telemetry (`faults`), status and fault events.
enum FaultBits : uint32_t {
  kFaultSensorNak = 1u << 0,  // the sensor did not acknowledge (absent/unplugged)
  kFaultSensorTimeout = 1u << 1,  // a bus transaction timed out (stuck bus)
  kFaultSensorStale = 1u << 2,  // no fresh sample within `sup.stale_limit_ms`
  kFaultSensorWrongId = 1u << 3,  // the device at the address does not behave as an MLX90393
  kFaultSensorError = 1u << 4,  // the sensor's status ERROR bit persisted
  kFaultHostTimeout = 1u << 5,  // host silent longer than `sup.host_timeout_ms`
  kFaultTickOverrun = 1u << 6,  // a tick overran its 1 ms
};
static const uint32_t kSensorFaultMask = kFaultSensorNak | kFaultSensorTimeout | kFaultSensorStale | kFaultSensorWrongId | kFaultSensorError;

// Protocol error codes; kOk = success.
enum class ErrorCode : uint8_t {
  kOk = 0,
  kUnknown = 1,  // E_UNKNOWN
  kArg = 2,  // E_ARG
  kRange = 3,  // E_RANGE
  kBusy = 4,  // E_BUSY
  kFault = 5,  // E_FAULT
  kCrc = 6,  // E_CRC
  kTooLong = 7,  // E_TOOLONG
  kReadonly = 8,  // E_READONLY
  kTable = 9,  // E_TABLE
  kSave = 10,  // E_SAVE
};

struct SensorConfig {
  uint8_t address;  // sensor.address [-] 7-bit I2C address (0x0C; 0x18 on newer Adafruit boards)
  uint8_t osr;  // sensor.osr [-] MLX90393 magnetic oversampling OSR
  uint8_t dig_filt;  // sensor.dig_filt [-] MLX90393 DIG_FILT; (osr,dig_filt) (0,0) (0,1) (1,0) are illegal
  float range_ut;  // sensor.range_ut [uT] largest |B| per axis expected; picks gain/resolution so it cannot clip
};

// theta_rad = zero_rad + atan2(v_y, v_x), v = W (B - offset): the whitening map that turns the rotating-field ellipse into a unit circle.
struct CalConfig {
  float offset_x_ut;  // cal.offset_x_ut [uT] field ellipse centre, X
  float offset_y_ut;  // cal.offset_y_ut [uT] field ellipse centre, Y
  float w_xx;  // cal.w_xx [1/uT] whitening matrix W, row x col x (identity/1000: ~1 mT -> unit circle)
  float w_xy;  // cal.w_xy [1/uT] whitening matrix W, row x col y
  float w_yx;  // cal.w_yx [1/uT] whitening matrix W, row y col x
  float w_yy;  // cal.w_yy [1/uT] whitening matrix W, row y col y
  float zero_rad;  // cal.zero_rad [rad] magnet angle at which the whitened field points along +x
};

struct LawConfig {
  float dc_voltage_v;  // dc.voltage_v [V] DC law: constant volts
  float sine_amplitude_v;  // sine.amplitude_v [V] Eq. 10 amplitude
  float sine_phase_deg;  // sine.phase_deg [deg] Eq. 10 phase phi
  float sine_offset_v;  // sine.offset_v [V] added to the sine
  float square_amplitude_v;  // square.amplitude_v [V] Eq. 11 high level
  float square_phase_deg;  // square.phase_deg [deg] Eq. 11 phase phi (the paper's choice: 3 pi / 2)
  float square_duty;  // square.duty [-] fraction of a turn at the high level
  uint16_t delay_samples;  // delay.samples [tick] Eq. 13's k in 1 ms ticks (the paper's 250: a quarter turn at 1 Hz)
  float delay_amplitude_v;  // delay.amplitude_v [V] Eq. 13's high level (the paper's 3 V)
  uint8_t delay_axis;  // delay.axis [-] sensor axis thresholded
  uint8_t delay_invert;  // delay.invert [-] high when the axis is below its midpoint
  float latency_ms;  // phase.latency_ms [ms] predict theta this far ahead of the DAC edge (sensor->IPMC delay)
  float table_phase_deg;  // table.phase_deg [deg] TABLE law phase phi: V = table(theta + phi) (upload: table begin)
};

// Two-point calibration of the DAC0 -> LM675 chain (code_a -> volts_a, code_b -> volts_b, measured at the IPMC terminals) and a soft limit.
struct OutputConfig {
  uint16_t cal_code_a;  // out.cal_code_a [code] output calibration point A: DAC code (written by outcal)
  float cal_volts_a;  // out.cal_volts_a [V] volts measured at the IPMC for point A (written by outcal)
  uint16_t cal_code_b;  // out.cal_code_b [code] output calibration point B: DAC code (written by outcal)
  float cal_volts_b;  // out.cal_volts_b [V] volts measured at the IPMC for point B (written by outcal)
  float limit_v;  // out.limit_v [V] soft output limit under the hard 3 V clamp
};

struct SupervisorConfig {
  uint16_t stale_limit_ms;  // sup.stale_limit_ms [ms] no fresh sample for longer -> sensor_stale fault
  uint16_t host_timeout_ms;  // sup.host_timeout_ms [ms] 0 = off; else mode OFF when the host is silent this long
};

struct TelemetryConfig {
  uint16_t decimation;  // tele.rate_hz [Hz] telemetry rate, 0 = off (1000 / a whole number of ticks)
};

// For a person at a serial terminal that does not echo locally.
struct TerminalConfig {
  uint8_t echo;  // term.echo [-] echo typed bytes (Backspace erases); set by `echo on|off` only
};

// The firmware's whole configuration: every member is a parameter (above).
struct Config {
  Mode mode;  // mode
  SensorConfig sensor;
  CalConfig cal;
  LawConfig law;
  OutputConfig out;
  SupervisorConfig sup;
  TelemetryConfig tele;
  TerminalConfig term;
};

}  // namespace meeso

// X(enumerator, "name", "parameter prefix of its keys", "keys its reply reports")
#define MEESO_MODES(X) \
  X(kOff, "off", "", "") \
  X(kDc, "dc", "dc.", "voltage_v") \
  X(kSine, "sine", "sine.", "amplitude_v phase_deg offset_v") \
  X(kSquare, "square", "square.", "amplitude_v phase_deg duty") \
  X(kDelay, "delay", "delay.", "samples amplitude_v") \
  X(kTable, "table", "table.", "phase_deg") \

// X(enumerator, "name")
#define MEESO_LOCK_STATES(X) \
  X(kNone, "none") \
  X(kAcquiring, "acquiring") \
  X(kLocked, "locked") \

// X(enumerator, "name")
#define MEESO_FAULTS(X) \
  X(kFaultSensorNak, "sensor_nak") \
  X(kFaultSensorTimeout, "sensor_timeout") \
  X(kFaultSensorStale, "sensor_stale") \
  X(kFaultSensorWrongId, "sensor_wrong_id") \
  X(kFaultSensorError, "sensor_error") \
  X(kFaultHostTimeout, "host_timeout") \
  X(kFaultTickOverrun, "tick_overrun") \

// X(enumerator, "name"), code 0 (success) included
#define MEESO_ERRORS(X) \
  X(kOk, "OK") \
  X(kUnknown, "E_UNKNOWN") \
  X(kArg, "E_ARG") \
  X(kRange, "E_RANGE") \
  X(kBusy, "E_BUSY") \
  X(kFault, "E_FAULT") \
  X(kCrc, "E_CRC") \
  X(kTooLong, "E_TOOLONG") \
  X(kReadonly, "E_READONLY") \
  X(kTable, "E_TABLE") \
  X(kSave, "E_SAVE") \

// X(TickSnapshot member, kind, digits): the frame's fields after "T", in order
#define MEESO_TELEMETRY_FIELDS(X) \
  X(seq, u32, 0) \
  X(tick, u32, 0) \
  X(bx_ut, fixed, 1) \
  X(by_ut, fixed, 1) \
  X(theta_rad, fixed, 4) \
  X(freq_hz, fixed, 3) \
  X(lock, u32, 0) \
  X(v_cmd_v, fixed, 4) \
  X(dac_code, u32, 0) \
  X(faults, hex, 0) \
  X(tick_us, u32, 0) \

// X(array identifier, count, "value name"...): the names of the enum parameters
#define MEESO_PARAM_ENUMS(X) \
  X(kEnumMode, 6, "off", "dc", "sine", "square", "delay", "table") \
  X(kEnumDelayAxis, 2, "x", "y") \

// X("name", ParamType, "unit", min, max, enum names or NULL, enum count, ParamStore,
//   Config member, read-only, default as a C value, default as a float, "meaning")
#define MEESO_PARAMS(X) \
  X("mode", kEnum, "-", 0.0f, 5.0f, kEnumMode, 6, kMode, mode, false, Mode::kOff, 0.0f, "active voltage law") \
  X("dc.voltage_v", kFloat, "V", -3.0f, 3.0f, NULL, 0, kF32, law.dc_voltage_v, false, 0.0f, 0.0f, "DC law: constant volts") \
  X("sine.amplitude_v", kFloat, "V", 0.0f, 3.0f, NULL, 0, kF32, law.sine_amplitude_v, false, 3.0f, 3.0f, "Eq. 10 amplitude") \
  X("sine.phase_deg", kFloat, "deg", -360.0f, 360.0f, NULL, 0, kF32, law.sine_phase_deg, false, 0.0f, 0.0f, "Eq. 10 phase phi") \
  X("sine.offset_v", kFloat, "V", -3.0f, 3.0f, NULL, 0, kF32, law.sine_offset_v, false, 0.0f, 0.0f, "added to the sine") \
  X("square.amplitude_v", kFloat, "V", 0.0f, 3.0f, NULL, 0, kF32, law.square_amplitude_v, false, 3.0f, 3.0f, "Eq. 11 high level") \
  X("square.phase_deg", kFloat, "deg", -360.0f, 360.0f, NULL, 0, kF32, law.square_phase_deg, false, 270.0f, 270.0f, "Eq. 11 phase phi (the paper's choice: 3 pi / 2)") \
  X("square.duty", kFloat, "-", 0.0f, 1.0f, NULL, 0, kF32, law.square_duty, false, 0.5f, 0.5f, "fraction of a turn at the high level") \
  X("delay.samples", kInt, "tick", 1.0f, 2000.0f, NULL, 0, kU16, law.delay_samples, false, 250, 250.0f, "Eq. 13's k in 1 ms ticks (the paper's 250: a quarter turn at 1 Hz)") \
  X("delay.amplitude_v", kFloat, "V", 0.0f, 3.0f, NULL, 0, kF32, law.delay_amplitude_v, false, 3.0f, 3.0f, "Eq. 13's high level (the paper's 3 V)") \
  X("delay.axis", kEnum, "-", 0.0f, 1.0f, kEnumDelayAxis, 2, kU8, law.delay_axis, false, 1, 1.0f, "sensor axis thresholded") \
  X("delay.invert", kBool, "-", 0.0f, 1.0f, NULL, 0, kU8, law.delay_invert, false, 0, 0.0f, "high when the axis is below its midpoint") \
  X("phase.latency_ms", kFloat, "ms", 0.0f, 50.0f, NULL, 0, kF32, law.latency_ms, false, 0.0f, 0.0f, "predict theta this far ahead of the DAC edge (sensor->IPMC delay)") \
  X("cal.offset_x_ut", kFloat, "uT", -100000.0f, 100000.0f, NULL, 0, kF32, cal.offset_x_ut, false, 0.0f, 0.0f, "field ellipse centre, X") \
  X("cal.offset_y_ut", kFloat, "uT", -100000.0f, 100000.0f, NULL, 0, kF32, cal.offset_y_ut, false, 0.0f, 0.0f, "field ellipse centre, Y") \
  X("cal.w_xx", kFloat, "1/uT", -1.0f, 1.0f, NULL, 0, kF32, cal.w_xx, false, 0.001f, 0.001f, "whitening matrix W, row x col x (identity/1000: ~1 mT -> unit circle)") \
  X("cal.w_xy", kFloat, "1/uT", -1.0f, 1.0f, NULL, 0, kF32, cal.w_xy, false, 0.0f, 0.0f, "whitening matrix W, row x col y") \
  X("cal.w_yx", kFloat, "1/uT", -1.0f, 1.0f, NULL, 0, kF32, cal.w_yx, false, 0.0f, 0.0f, "whitening matrix W, row y col x") \
  X("cal.w_yy", kFloat, "1/uT", -1.0f, 1.0f, NULL, 0, kF32, cal.w_yy, false, 0.001f, 0.001f, "whitening matrix W, row y col y") \
  X("cal.zero_rad", kFloat, "rad", -6.2832f, 6.2832f, NULL, 0, kF32, cal.zero_rad, false, 0.0f, 0.0f, "magnet angle at which the whitened field points along +x") \
  X("out.cal_code_a", kInt, "code", 0.0f, 4095.0f, NULL, 0, kU16, out.cal_code_a, true, 0, 0.0f, "output calibration point A: DAC code (written by outcal)") \
  X("out.cal_volts_a", kFloat, "V", -20.0f, 20.0f, NULL, 0, kF32, out.cal_volts_a, true, -3.0f, -3.0f, "volts measured at the IPMC for point A (written by outcal)") \
  X("out.cal_code_b", kInt, "code", 0.0f, 4095.0f, NULL, 0, kU16, out.cal_code_b, true, 4095, 4095.0f, "output calibration point B: DAC code (written by outcal)") \
  X("out.cal_volts_b", kFloat, "V", -20.0f, 20.0f, NULL, 0, kF32, out.cal_volts_b, true, 3.0f, 3.0f, "volts measured at the IPMC for point B (written by outcal)") \
  X("out.limit_v", kFloat, "V", 0.0f, 3.0f, NULL, 0, kF32, out.limit_v, false, 3.0f, 3.0f, "soft output limit under the hard 3 V clamp") \
  X("sensor.address", kInt, "-", 12.0f, 31.0f, NULL, 0, kU8, sensor.address, false, 12, 12.0f, "7-bit I2C address (0x0C; 0x18 on newer Adafruit boards)") \
  X("sensor.osr", kInt, "-", 0.0f, 3.0f, NULL, 0, kU8, sensor.osr, false, 0, 0.0f, "MLX90393 magnetic oversampling OSR") \
  X("sensor.dig_filt", kInt, "-", 0.0f, 7.0f, NULL, 0, kU8, sensor.dig_filt, false, 2, 2.0f, "MLX90393 DIG_FILT; (osr,dig_filt) (0,0) (0,1) (1,0) are illegal") \
  X("sensor.range_ut", kFloat, "uT", 100.0f, 50000.0f, NULL, 0, kF32, sensor.range_ut, false, 5000.0f, 5000.0f, "largest |B| per axis expected; picks gain/resolution so it cannot clip") \
  X("sup.stale_limit_ms", kInt, "ms", 2.0f, 1000.0f, NULL, 0, kU16, sup.stale_limit_ms, false, 20, 20.0f, "no fresh sample for longer -> sensor_stale fault") \
  X("sup.host_timeout_ms", kInt, "ms", 0.0f, 60000.0f, NULL, 0, kU16, sup.host_timeout_ms, false, 0, 0.0f, "0 = off; else mode OFF when the host is silent this long") \
  X("tele.rate_hz", kInt, "Hz", 0.0f, 1000.0f, NULL, 0, kTeleRate, tele.decimation, false, 0, 0.0f, "telemetry rate, 0 = off (1000 / a whole number of ticks)") \
  X("table.phase_deg", kFloat, "deg", -360.0f, 360.0f, NULL, 0, kF32, law.table_phase_deg, false, 0.0f, 0.0f, "TABLE law phase phi: V = table(theta + phi) (upload: table begin)") \
  X("term.echo", kBool, "-", 0.0f, 1.0f, NULL, 0, kU8, term.echo, true, 0, 0.0f, "echo typed bytes (Backspace erases); set by `echo on|off` only") \

#endif  // MEESO_CORE_CONTRACT_GEN_H
