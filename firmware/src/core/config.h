// The firmware's whole configuration as one plain struct. Every field is
// reachable through the parameter table (params.h) under the name given in
// the trailing comment; that name is used unchanged by the protocol, the host,
// the simulator and the docs. Defaults live in config_defaults().
#ifndef MEESO_CORE_CONFIG_H
#define MEESO_CORE_CONFIG_H

#include <stdint.h>

namespace meeso {

// The hard safety limit of the IPMC drive. No parameter, command or
// calibration can raise it (electrolysis damage above ~3 V, see docs/safety.md).
static const float kHardLimitV = 3.0f;

enum class Mode : uint8_t { kOff = 0, kDc = 1, kSine = 2, kSquare = 3, kDelay = 4 };

struct SensorConfig {
  uint8_t address;     // sensor.address      7-bit I2C address (0x0C default; 0x18 on newer Adafruit boards)
  uint8_t osr;         // sensor.osr          0..3, magnetic oversampling
  uint8_t dig_filt;    // sensor.dig_filt     0..7; (osr,dig_filt) in {(0,0),(0,1),(1,0)} is illegal
  float range_ut;      // sensor.range_ut     largest |B| per axis expected; picks gain/resolution so it cannot clip
};

struct CalConfig {
  // theta_rad = zero_rad + atan2(v_y, v_x), v = W (B - offset): the whitening
  // map that turns the rotating-field ellipse into a unit circle.
  float offset_x_ut;  // cal.offset_x_ut
  float offset_y_ut;  // cal.offset_y_ut
  float w_xx;         // cal.w_xx   [1/uT]
  float w_xy;         // cal.w_xy   [1/uT]
  float w_yx;         // cal.w_yx   [1/uT]
  float w_yy;         // cal.w_yy   [1/uT]
  float zero_rad;     // cal.zero_rad   magnet angle at which the whitened field points along +x
};

struct LawConfig {
  float dc_voltage_v;       // dc.voltage_v       [-3, 3]
  float sine_amplitude_v;   // sine.amplitude_v   [0, 3]
  float sine_phase_deg;     // sine.phase_deg     [-360, 360]   (phi of Eq. 10)
  float sine_offset_v;      // sine.offset_v      [-3, 3]
  float square_amplitude_v; // square.amplitude_v [0, 3]
  float square_phase_deg;   // square.phase_deg   [-360, 360]   (phi of Eq. 11)
  float square_duty;        // square.duty        [0, 1]        fraction of a turn at amplitude
  uint16_t delay_samples;   // delay.samples      [1, kDelayMaxSamples]  k of Eq. 13
  float delay_amplitude_v;  // delay.amplitude_v  [0, 3]        the "3 V" of Eq. 13
  uint8_t delay_axis;       // delay.axis         0 = sensor X, 1 = sensor Y
  uint8_t delay_invert;     // delay.invert       0/1: high when the axis is below its midpoint
  float latency_ms;         // phase.latency_ms   [0, 50] predict theta this far ahead of the DAC edge
};

struct OutputConfig {
  // Two-point calibration of the DAC0 -> LM675 chain: code_a -> volts_a,
  // code_b -> volts_b, measured at the IPMC terminals.
  uint16_t cal_code_a;  // out.cal_code_a
  float cal_volts_a;    // out.cal_volts_a
  uint16_t cal_code_b;  // out.cal_code_b
  float cal_volts_b;    // out.cal_volts_b
  float limit_v;        // out.limit_v   [0, 3]  a softer limit under the hard 3 V clamp
};

struct SupervisorConfig {
  uint16_t stale_limit_ms;   // sup.stale_limit_ms  [2, 1000] no fresh sample for longer -> sensor fault
  uint16_t host_timeout_ms;  // sup.host_timeout_ms [0, 60000] 0 = off; else OFF when the host is silent this long
};

struct TelemetryConfig {
  uint16_t decimation;  // tele.rate_hz is exposed; stored as ticks per frame, 0 = off
};

struct Config {
  Mode mode;  // mode
  SensorConfig sensor;
  CalConfig cal;
  LawConfig law;
  OutputConfig out;
  SupervisorConfig sup;
  TelemetryConfig tele;
};

static const uint16_t kDelayMaxSamples = 2000;

Config config_defaults();

}  // namespace meeso

#endif  // MEESO_CORE_CONFIG_H
