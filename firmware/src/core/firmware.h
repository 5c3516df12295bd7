// The whole portable firmware behind two entry points.
//
//   tick()    : hard real-time, once per 1 ms tick, right after the board has
//               written the previous tick's DAC code at the edge. Bounded work:
//               one sensor-driver step, the phase tracker, the voltage law, the
//               output stage and the supervisor; it leaves the DAC code for the
//               next edge in next_dac_code(). On the Due it runs in the TC3 ISR.
//   service() : background (the Due's loop()). Consumes host bytes, executes at
//               most one command line per call, formats telemetry snapshots into
//               the host link without ever blocking. Configuration changes reach
//               the tick through a single-slot mailbox that tick() applies at its
//               start, so a command never tears the tick's view of the config.
//
// No heap, no exceptions, no RTTI: every buffer is a member with a fixed size.
#ifndef MEESO_CORE_FIRMWARE_H
#define MEESO_CORE_FIRMWARE_H

#include <stdint.h>

#include "board.h"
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

#endif  // MEESO_CORE_FIRMWARE_H
