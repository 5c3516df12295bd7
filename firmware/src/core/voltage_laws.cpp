#include "voltage_laws.h"

#include "fastmath.h"

namespace meeso {

namespace {
// A crossing is found when the sample after it arrives, 1-3 ms + up to a
// sample period after the crossing; with a gap that is still under
// kGapPeriods periods (below) this caps the ticks ever rewritten, so the
// rewrite stays a short loop in the tick.
const uint16_t kMaxRewriteTicks = 32;
// Interpolating over more than a few sample periods would guess where a
// crossing lay inside a sensor fault or gap: then the new level counts from
// the first sample after it (the moment that sample stands for).
const uint32_t kGapPeriods = 3;
}  // namespace

void BitDelayLine::reset() {
  // O(1), so a mode change in the tick stays cheap: bits older than count_
  // are never read (filled()), so their stale values do not matter.
  head_ = 0;
  count_ = 0;
}

void BitDelayLine::push(bool bit) {
  uint8_t mask = static_cast<uint8_t>(1u << (head_ & 7u));
  if (bit) {
    bits_[head_ >> 3] = static_cast<uint8_t>(bits_[head_ >> 3] | mask);
  } else {
    bits_[head_ >> 3] = static_cast<uint8_t>(bits_[head_ >> 3] & ~mask);
  }
  head_ = static_cast<uint16_t>(head_ + 1u == kDelayMaxSamples ? 0u : head_ + 1u);
  if (count_ < kDelayMaxSamples) ++count_;
}

void BitDelayLine::set_recent(uint16_t n, bool bit) {
  if (n > count_) n = count_;
  uint16_t pos = head_;
  for (uint16_t i = 0; i < n; ++i) {
    pos = static_cast<uint16_t>(pos == 0 ? kDelayMaxSamples - 1u : pos - 1u);
    const uint8_t mask = static_cast<uint8_t>(1u << (pos & 7u));
    if (bit) {
      bits_[pos >> 3] = static_cast<uint8_t>(bits_[pos >> 3] | mask);
    } else {
      bits_[pos >> 3] = static_cast<uint8_t>(bits_[pos >> 3] & ~mask);
    }
  }
}

bool BitDelayLine::delayed(uint16_t k) const {
  if (!filled(k)) return false;
  uint16_t pos = static_cast<uint16_t>(head_ >= k ? head_ - k : head_ + kDelayMaxSamples - k);
  return (bits_[pos >> 3] >> (pos & 7u)) & 1u;
}

void VoltageLaws::reset() {
  line_.reset();
  have_prev_ = false;
  prev_axis_ = 0;
  prev_field_ut_ = 0.0f;
  prev_t_us_ = 0;
  // Keys that no float has as its bits... NaN patterns are rejected by the
  // parameter table, and a stale key only costs one recomputation.
  sine_phase_key_ = square_phase_key_ = duty_key_ = 0xffffffffu;
  sine_phase_bam_ = square_phase_bam_ = duty_bam_ = 0;
  duty_full_ = false;
}

uint32_t VoltageLaws::phase_bam_(float deg, uint32_t* key, uint32_t* bam) {
  uint32_t k = float_bits(deg);
  if (k != *key) {
    *key = k;
    *bam = deg_to_bam(deg);
  }
  return *bam;
}

// A fresh sample, after this tick's bit was pushed with its level: if it
// and the previous sample straddle the midpoint, the bits from the crossing
// on are rewritten (they were pushed with the old level while the crossing
// was still unknown).
void VoltageLaws::delay_sample_(const Config& cfg, const LawInputs& in, float mid) {
  const uint8_t axis = cfg.law.delay_axis;
  const bool ok_prev = have_prev_ && prev_axis_ == axis;
  const float f1 = prev_field_ut_;
  const uint32_t t1 = prev_t_us_;
  have_prev_ = true;
  prev_axis_ = axis;
  prev_field_ut_ = in.axis_field_ut;
  prev_t_us_ = in.sample_t_us;
  if (!ok_prev) return;  // first sample, or another axis: nothing to place between
  // Compares first: most samples cross nothing, and a soft-float subtract
  // costs more than a compare.
  const bool b2 = in.axis_field_ut >= mid;
  if ((f1 >= mid) == b2) return;
  // Unsigned differences of the 32-bit clock are right across its wrap.
  const uint32_t dt_us = in.sample_t_us - t1;
  // At most 3 * (134070 + 1000) us (OSR 3, DIG_FILT 7) < 2^19.
  const uint32_t gap_us = kGapPeriods * (in.sample_xy_us + kTickUs);
  uint32_t tc_us = in.sample_t_us;
  if (dt_us <= gap_us) {
    // Linear interpolation; the signs differ, so v1 - v2 != 0 and the
    // fraction lies in [0, 1]. One float divide per crossing; the fraction
    // in 1/4096 (< 0.5 us at a 2 ms sample period) so the product with
    // dt (< 2^19) stays a 32-bit integer multiply.
    const float v1 = f1 - mid;
    const float frac = v1 / (v1 - (in.axis_field_ut - mid));
    const uint32_t q = static_cast<uint32_t>(frac * 4096.0f);  // 0..4096
    tc_us = t1 + ((dt_us * q + 2048u) >> 12);
  }
  // Bit j stands for tick j's time: the ticks at or after tc are this one and
  // the (now - tc) / 1 ms before it. A crossing stamped after now (it cannot
  // be, the sample was converted before it was read) counts from this tick.
  const uint32_t back_us = in.now_us - tc_us;
  if (back_us > 0x7fffffffu) return;  // this tick's bit already has the new level
  const uint32_t back_ticks = back_us / kTickUs;  // 32-bit divide: one instruction on the M3
  const uint16_t n = back_ticks >= kMaxRewriteTicks ? kMaxRewriteTicks : static_cast<uint16_t>(back_ticks + 1u);
  line_.set_recent(n, b2);
}

float VoltageLaws::delay_(const Config& cfg, const LawInputs& in) {
  uint16_t k = cfg.law.delay_samples;
  if (!in.have_sample) {
    // No signal: a line with a hole would no longer be a delay of it; start
    // again (0 V for k ticks) when samples come back.
    line_.reset();
    have_prev_ = false;
    return 0.0f;
  }
  const float mid = cfg.law.delay_axis == 0 ? cfg.cal.offset_x_ut : cfg.cal.offset_y_ut;
  // sign(b - mid) with sign(0) = +1 (Eq. 12): at the midpoint the bit is
  // high. For finite floats b - mid >= 0 is exactly b >= mid. The held
  // sample is this tick's level unless a fresh one moves the crossing.
  line_.push(in.axis_field_ut >= mid);
  if (in.sample_fresh || !have_prev_) delay_sample_(cfg, in, mid);
  // The code goes out at now + 1 tick and Eq. 13 reads b k ticks before
  // that: the bit of tick now + 1 - k, the (k-1)-th before this tick's
  // (k = 1: this tick's bit).
  if (!line_.filled(k)) return 0.0f;
  bool out = line_.delayed(k);
  if (cfg.law.delay_invert) out = !out;
  return out ? cfg.law.delay_amplitude_v : 0.0f;
}

float VoltageLaws::evaluate(const Config& cfg, const LawInputs& in) {
  switch (cfg.mode) {
    case Mode::kDc:
      return cfg.law.dc_voltage_v;
    case Mode::kSine: {
      if (!in.locked) return 0.0f;
      uint32_t x = rad_to_bam(in.theta_rad) +
                   phase_bam_(cfg.law.sine_phase_deg, &sine_phase_key_, &sine_phase_bam_);
      float s = static_cast<float>(bam_sin_q30(x)) * (1.0f / 1073741824.0f);
      return cfg.law.sine_amplitude_v * s + cfg.law.sine_offset_v;
    }
    case Mode::kSquare: {
      if (!in.locked) return 0.0f;
      uint32_t x = rad_to_bam(in.theta_rad) +
                   phase_bam_(cfg.law.square_phase_deg, &square_phase_key_, &square_phase_bam_);
      uint32_t dk = float_bits(cfg.law.square_duty);
      if (dk != duty_key_) {
        duty_key_ = dk;
        float d = cfg.law.square_duty;
        duty_full_ = d >= 1.0f;
        // Duty as a fraction of 2^32, through 2^28 to stay within int32.
        duty_bam_ = d > 0.0f && !duty_full_ ? static_cast<uint32_t>(static_cast<int32_t>(d * 268435456.0f)) << 4 : 0u;
      }
      return duty_full_ || x < duty_bam_ ? cfg.law.square_amplitude_v : 0.0f;
    }
    case Mode::kDelay:
      return delay_(cfg, in);
    case Mode::kOff:
    default:
      return 0.0f;
  }
}

}  // namespace meeso
