// The voltage laws: what the IPMC should see this tick, before the output
// stage's clamps. Periodic laws run on the magnet angle, not on time, so the
// phase holds at any magnet speed (the paper's Eq. 10/11 were written for
// 1 Hz with a known start angle; on the angle they are the same law).
//
//   OFF    0 V
//   DC     dc.voltage_v
//   SINE   A sin(theta + phi) + offset                  (Eq. 10)
//   SQUARE A if frac((theta + phi) / 2pi) < duty else 0  (Eq. 11 at duty 0.5,
//          sign(0) = +1 per Eq. 12: high on [0, pi), and at theta + phi = 0)
//   DELAY  Eq. 13: the delay axis thresholded at its calibrated midpoint,
//          pushed every tick (the latest sample held, as the paper's DAQ
//          sampled the held analog output) into a k-tick delay line; A when
//          the bit k ticks ago is 1 (delay.invert flips the bit).
// SINE and SQUARE give 0 V until the tracker is locked; DELAY gives 0 V until
// k ticks with a sample have been pushed since reset().
//
// Angles are handled as binary angles (fastmath.h); the phase and duty
// conversions are cached and redone only when their configured value changes.
#ifndef MEESO_CORE_VOLTAGE_LAWS_H
#define MEESO_CORE_VOLTAGE_LAWS_H

#include <stdint.h>

#include "config.h"

namespace meeso {

struct LawInputs {
  float theta_rad;      // predicted magnet angle at the DAC edge (+ latency)
  bool locked;          // tracker locked
  bool have_sample;     // at least one sample since the driver came up
  float axis_field_ut;  // latest sample of the delay axis (held)
};

// k-tick delay line of bits (a bit per tick, not a float: 250 bytes for 2000).
class BitDelayLine {
 public:
  BitDelayLine() : bits_() { reset(); }
  void reset();
  void push(bool bit);
  // The bit pushed k pushes ago (k = 1: the previous push); false if fewer
  // than k bits were pushed or k is out of range.
  bool delayed(uint16_t k) const;
  bool filled(uint16_t k) const { return k >= 1 && k <= kDelayMaxSamples && count_ >= k; }

 private:
  uint8_t bits_[(kDelayMaxSamples + 7) / 8];
  uint16_t head_;   // next write position
  uint16_t count_;  // pushes so far, saturating at kDelayMaxSamples
};

class VoltageLaws {
 public:
  VoltageLaws() { reset(); }
  void reset();  // on mode change: clears the delay line
  float evaluate(const Config& cfg, const LawInputs& in);  // once per tick

 private:
  float delay_(const Config& cfg, const LawInputs& in);
  uint32_t phase_bam_(float deg, uint32_t* key, uint32_t* bam);

  BitDelayLine line_;
  // Caches keyed by the float bit patterns of the configured values.
  uint32_t sine_phase_key_, sine_phase_bam_;
  uint32_t square_phase_key_, square_phase_bam_;
  uint32_t duty_key_, duty_bam_;
  bool duty_full_;  // duty >= 1: high all turn (duty_bam_ cannot say 2^32)
};

}  // namespace meeso

#endif  // MEESO_CORE_VOLTAGE_LAWS_H
