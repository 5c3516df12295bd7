// Shared firmware types: the per-tick telemetry snapshot, and through config.h
// the contract's fault bits, lock states and tick period. Split from firmware.h
// so the parts (driver, tracker, supervisor, telemetry) can use them while
// firmware.h composes those parts by value.
#ifndef MEESO_CORE_FIRMWARE_TYPES_H
#define MEESO_CORE_FIRMWARE_TYPES_H

#include <stdint.h>

#include "config.h"

namespace meeso {

// The fault bits (FaultBits, kSensorFaultMask), LockState and kTickUs (the one
// tick period of every part) come from the contract (contract_gen.h).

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
