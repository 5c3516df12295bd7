// Simulated microsecond clock for native and QEMU runs: time moves only when
// the owner advances it, which makes every run reproducible.
#ifndef MEESO_NATIVE_SIM_CLOCK_H
#define MEESO_NATIVE_SIM_CLOCK_H

#include <stdint.h>

namespace meeso {

class SimClock {
 public:
  SimClock() : t_us_(0) {}
  uint64_t now_us() const { return t_us_; }
  void advance_us(uint32_t dt_us) { t_us_ += dt_us; }

 private:
  uint64_t t_us_;
};

}  // namespace meeso

#endif  // MEESO_NATIVE_SIM_CLOCK_H
