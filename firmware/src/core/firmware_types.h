// Shared firmware types: fault bits, lock state and the per-tick telemetry
// snapshot. Split from firmware.h so the parts (driver, tracker, supervisor,
// telemetry) can use them while firmware.h composes those parts by value.
#ifndef MEESO_CORE_FIRMWARE_TYPES_H
#define MEESO_CORE_FIRMWARE_TYPES_H

#include <stdint.h>

#include "config.h"

namespace meeso {

// Fault bits, reported in telemetry (`faults`) and status. One name each,
// shared with the protocol docs and the host.
enum FaultBits : uint32_t {
  kFaultSensorNak = 1u << 0,      // sensor did not acknowledge (absent/unplugged)
  kFaultSensorTimeout = 1u << 1,  // bus transaction timed out (stuck bus)
  kFaultSensorStale = 1u << 2,    // no fresh sample within sup.stale_limit_ms
  kFaultSensorWrongId = 1u << 3,  // the device at the address is not an MLX90393 as configured
  kFaultSensorError = 1u << 4,    // status ERROR bit persisted
  kFaultHostTimeout = 1u << 5,    // host silent longer than sup.host_timeout_ms
  kFaultTickOverrun = 1u << 6,    // a tick did not finish before the next edge
};
static const uint32_t kSensorFaultMask = kFaultSensorNak | kFaultSensorTimeout |
                                         kFaultSensorStale | kFaultSensorWrongId |
                                         kFaultSensorError;

enum class LockState : uint8_t { kNone = 0, kAcquiring = 1, kLocked = 2 };

// A snapshot of one tick, as telemetry carries it (see docs/protocol.md).
struct TickSnapshot {
  uint32_t seq;          // telemetry frame number (counts dropped frames too)
  uint32_t tick;         // device tick count since boot
  float bx_ut;           // latest sensor X field
  float by_ut;           // latest sensor Y field
  float theta_rad;       // estimated magnet angle at the DAC edge, [0, 2pi)
  float freq_hz;         // estimated magnet frequency, signed by rotation sense
  uint8_t lock;          // LockState
  uint8_t mode;          // Mode
  float v_cmd_v;         // commanded volts for the next edge, after every clamp
  uint16_t dac_code;     // DAC code for the next edge
  uint32_t faults;       // active FaultBits
  uint32_t tick_us;      // compute time of the previous tick (board-measured)
};

}  // namespace meeso

#endif  // MEESO_CORE_FIRMWARE_TYPES_H
