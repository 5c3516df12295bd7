#include "voltage_laws.h"

#include "fastmath.h"

namespace meeso {

void BitDelayLine::reset() {
  for (uint16_t i = 0; i < sizeof(bits_); ++i) bits_[i] = 0;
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

void VoltageLaws::reset() { line_.reset(); }

float VoltageLaws::delay_(const Config& cfg, const LawInputs& in) {
  uint16_t k = cfg.law.delay_samples;
  // Eq. 13 reads the signal k samples back: the bit pushed k ticks before
  // this one, so push after reading (k = 1 is the previous tick's bit).
  bool out = line_.delayed(k);
  bool ok = line_.filled(k);
  if (in.have_sample) {
    float mid = cfg.law.delay_axis == 0 ? cfg.cal.offset_x_ut : cfg.cal.offset_y_ut;
    // sign(0) = +1 (Eq. 12): at the midpoint the bit is high.
    line_.push(in.axis_field_ut - mid >= 0.0f);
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
      float x = in.theta_rad + cfg.law.sine_phase_deg * kDegToRad;
      return cfg.law.sine_amplitude_v * fast_sin(x) + cfg.law.sine_offset_v;
    }
    case Mode::kSquare: {
      if (!in.locked) return 0.0f;
      float x = wrap_2pi(in.theta_rad + cfg.law.square_phase_deg * kDegToRad);
      return x < cfg.law.square_duty * kTwoPi ? cfg.law.square_amplitude_v : 0.0f;
    }
    case Mode::kDelay:
      return delay_(cfg, in);
    case Mode::kOff:
    default:
      return 0.0f;
  }
}

}  // namespace meeso
