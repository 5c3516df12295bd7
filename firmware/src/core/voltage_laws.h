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
//   DELAY  Eq. 13: u(t) = A when b(t - k Ts) >= its calibrated midpoint
//          (delay.invert flips the bit), on the continuous field b. The line
//          holds one bit per tick: bit j says where b was at tick j's time.
//          Samples arrive every ~2 ms, 1-3 ms after the moment they stand
//          for, so the latest sample alone would put each crossing up to
//          ~5 ticks late. When two consecutive samples straddle the midpoint
//          the crossing time is interpolated between them and the bits of the
//          ticks from that time on, already pushed with the old value, are
//          rewritten. The code for the edge at now + 1 tick reads the bit of
//          tick now + 1 - k, so the output flips at the first DAC edge at or
//          after crossing + k Ts (within one tick of Eq. 13) whenever the
//          crossing is known before that edge (k > the sensor latency).
// SINE and SQUARE give 0 V until the tracker is locked; DELAY gives 0 V until
// k ticks with a sample have been pushed since reset(), and restarts (0 V
// for k ticks) when the samples stop (have_sample false).
//
// Angles are handled as binary angles (fastmath.h); the phase and duty
// conversions are cached and redone only when their configured value changes.
#ifndef MEESO_CORE_VOLTAGE_LAWS_H
#define MEESO_CORE_VOLTAGE_LAWS_H

#include <stdint.h>

#include "config.h"
#include "firmware_types.h"

namespace meeso {

struct LawInputs {
  float theta_rad;      // predicted magnet angle at the DAC edge (+ latency)
  bool locked;          // tracker locked
  bool have_sample;     // at least one sample since the driver came up
  float axis_field_ut;  // latest sample of the delay axis (held)
  bool sample_fresh;    // axis_field_ut is a sample that arrived this tick
  uint32_t sample_t_us;  // time the held sample stands for (low 32 bits of us)
  uint32_t now_us;       // this tick's time, same clock; its code goes out at now + 1 tick
  uint32_t sample_xy_us;  // the sensor's X+Y measurement time (the driver's xy_time_us()):
                          // with a tick it is the regular time between two samples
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
  // Overwrites the n most recent bits (the last push included) with `bit`;
  // n is capped at the bits pushed so far.
  void set_recent(uint16_t n, bool bit);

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
  void delay_sample_(const Config& cfg, const LawInputs& in, float mid);
  uint32_t phase_bam_(float deg, uint32_t* key, uint32_t* bam);

  BitDelayLine line_;
  // The previous sample of the delay axis, to place a midpoint crossing
  // between it and the next one.
  bool have_prev_;
  uint8_t prev_axis_;
  float prev_field_ut_;
  uint32_t prev_t_us_;
  // Caches keyed by the float bit patterns of the configured values.
  uint32_t sine_phase_key_, sine_phase_bam_;
  uint32_t square_phase_key_, square_phase_bam_;
  uint32_t duty_key_, duty_bam_;
  bool duty_full_;  // duty >= 1: high all turn (duty_bam_ cannot say 2^32)
};

}  // namespace meeso

#endif  // MEESO_CORE_VOLTAGE_LAWS_H
