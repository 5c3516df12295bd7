// Decides, once per tick, whether the output may be energised, and keeps the
// fault bits (FaultBits of firmware.h): active = true this tick, latched =
// ever active since the last clear.
//
//   - mode OFF: never energised (boot state: 0 V, amplifier line off).
//   - any sensor fault bit: not energised in the very tick it is reported
//     (the DAC shows the 0 V code at the next edge); the mode is kept and the
//     output resumes by itself once the sensor is healthy (the laws keep SINE/
//     SQUARE at 0 V until the tracker has re-locked).
//   - host silent longer than sup.host_timeout_ms (0 = off): not energised and
//     host_timed_out() asks the composition to switch the mode to OFF (the
//     supervisor never edits the configuration itself).
//   - tick overrun: counted and reported, output unaffected.
#ifndef MEESO_CORE_SUPERVISOR_H
#define MEESO_CORE_SUPERVISOR_H

#include <stdint.h>

#include "config.h"
#include "firmware_types.h"

namespace meeso {

class Supervisor {
 public:
  Supervisor() { reset(); }
  void reset();
  // Once per tick: returns true if the output may be energised this tick.
  bool step(const Config& cfg, uint32_t sensor_faults, uint64_t now_us, uint64_t last_host_us,
            bool overrun);
  uint32_t active() const { return active_; }
  uint32_t latched() const { return latched_; }
  void clear_latched() { latched_ = active_; }
  uint32_t overruns() const { return overruns_; }
  bool energised() const { return energised_; }
  // True while the host link is timed out: the composition sets mode OFF.
  bool host_timed_out() const { return (active_ & kFaultHostTimeout) != 0; }
  // Bits that became active / inactive in the last step (for "! fault" events).
  uint32_t raised() const { return raised_; }
  uint32_t cleared() const { return cleared_; }

 private:
  uint32_t active_;
  uint32_t latched_;
  uint32_t raised_;
  uint32_t cleared_;
  uint32_t overruns_;
  bool energised_;
};

}  // namespace meeso

#endif  // MEESO_CORE_SUPERVISOR_H
