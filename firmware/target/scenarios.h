// Golden scenarios shared by the native and the Cortex-M3 (QEMU) builds of the
// scenario runner. Each one is plain data: a magnet-frequency program, host
// command lines fed at given ticks and sensor faults switched at given ticks.
// Everything the firmware sees derives deterministically from this table, so
// both builds must produce the same DAC code sequence and the same host bytes.
#ifndef MEESO_TARGET_SCENARIOS_H
#define MEESO_TARGET_SCENARIOS_H

#include <stdint.h>

namespace scenario {

enum class EventKind : uint8_t {
  kCommand,    // text: one host line (the runner appends "\n")
  kFreq,       // value: new magnet frequency, Hz (signed: rotation sense)
  kFaultOn,    // fault: a meeso_native_fault value (meeso_native.h)
  kFaultOff,
};

struct Event {
  uint32_t tick;
  EventKind kind;
  const char* text;
  float value;
  int fault;
};

struct Scenario {
  const char* name;
  uint32_t ticks;
  uint32_t seed;       // noise and boot id
  float freq_hz;       // magnet frequency at tick 0
  float noise_ut;      // Gaussian field noise per axis, RMS
  const Event* events;  // sorted by tick
  uint32_t n_events;
  // At least this many distinct DAC codes must appear (what the commanded
  // laws must produce): guards the comparison against passing on an output
  // that is trivially equal because it is stuck (e.g. 0 V throughout).
  uint32_t min_distinct_codes;
};

uint32_t count();
const Scenario& get(uint32_t i);

// The rig geometry every scenario uses: the field at the sensor is the
// ellipse B = c + M (cos theta, sin theta) of a dipole turning in a plane
// (the paper's Eq. 1 at a fixed point, docs/reference/paper.md §2), with a constant Z component.
static const float kCentreXUt = 150.0f;
static const float kCentreYUt = -60.0f;
static const float kMxxUt = 800.0f;  // M = [[800, 120], [0, -400]] uT
static const float kMxyUt = 120.0f;
static const float kMyyUt = -400.0f;
static const float kBzUt = 30.0f;

}  // namespace scenario

#endif  // MEESO_TARGET_SCENARIOS_H
