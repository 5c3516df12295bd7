#include "voltage_laws.h"

#include "fastmath.h"

namespace meeso {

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

bool BitDelayLine::delayed(uint16_t k) const {
  if (!filled(k)) return false;
  uint16_t pos = static_cast<uint16_t>(head_ >= k ? head_ - k : head_ + kDelayMaxSamples - k);
  return (bits_[pos >> 3] >> (pos & 7u)) & 1u;
}

void VoltageLaws::reset() {
  line_.reset();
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

float VoltageLaws::delay_(const Config& cfg, const LawInputs& in) {
  uint16_t k = cfg.law.delay_samples;
  // Eq. 13 reads the signal k samples back: the bit pushed k ticks before
  // this one, so push after reading (k = 1 is the previous tick's bit).
  bool out = line_.delayed(k);
  bool ok = line_.filled(k);
  if (in.have_sample) {
    float mid = cfg.law.delay_axis == 0 ? cfg.cal.offset_x_ut : cfg.cal.offset_y_ut;
    // sign(b - mid) with sign(0) = +1 (Eq. 12): at the midpoint the bit is
    // high. For finite floats b - mid >= 0 is exactly b >= mid.
    line_.push(in.axis_field_ut >= mid);
  }
  if (!ok) return 0.0f;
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
