#include "supervisor.h"

namespace meeso {

void Supervisor::reset() {
  active_ = 0;
  latched_ = 0;
  raised_ = 0;
  cleared_ = 0;
  overruns_ = 0;
  energised_ = false;
}

bool Supervisor::step(const Config& cfg, uint32_t sensor_faults, uint64_t now_us,
                      uint64_t last_host_us, bool overrun) {
  uint32_t a = sensor_faults & kSensorFaultMask;
  if (cfg.sup.host_timeout_ms != 0) {
    // A last_host_us in the future (clock set after it) counts as just heard.
    uint64_t silent_us = now_us > last_host_us ? now_us - last_host_us : 0;
    if (silent_us > static_cast<uint64_t>(cfg.sup.host_timeout_ms) * 1000u) {
      a |= kFaultHostTimeout;
    }
  }
  if (overrun) {
    a |= kFaultTickOverrun;
    if (overruns_ != 0xffffffffu) ++overruns_;
  }
  raised_ = a & ~active_;
  cleared_ = active_ & ~a;
  active_ = a;
  latched_ |= a;
  energised_ = cfg.mode != Mode::kOff && (a & (kSensorFaultMask | kFaultHostTimeout)) == 0;
  return energised_;
}

}  // namespace meeso
