#include "output_stage.h"

#include "fastmath.h"

namespace meeso {

const float OutputStage::kMinSlopeVPerCode = 1e-4f;
const float OutputStage::kMaxSlopeVPerCode = 0.1f;

namespace {

float abs_f(float x) { return x < 0.0f ? -x : x; }

int32_t clamp_code(int32_t c) {
  if (c < 0) return 0;
  if (c > kDacMaxCode) return kDacMaxCode;
  return c;
}

}  // namespace

OutputConfig OutputStage::default_config_() { return config_defaults().out; }

OutputStage::OutputStage() { configure(default_config_()); }

bool OutputStage::calibration_valid(const OutputConfig& c) {
  if (c.cal_code_a > kDacMaxCode || c.cal_code_b > kDacMaxCode) return false;
  if (c.cal_code_a == c.cal_code_b) return false;
  if (!is_finite(c.cal_volts_a) || !is_finite(c.cal_volts_b)) return false;
  if (!(c.limit_v >= 0.0f) || !is_finite(c.limit_v)) return false;
  float dcode = static_cast<float>(c.cal_code_b) - static_cast<float>(c.cal_code_a);
  float slope = (c.cal_volts_b - c.cal_volts_a) / dcode;
  float mag = abs_f(slope);
  if (!(mag >= kMinSlopeVPerCode) || !(mag <= kMaxSlopeVPerCode)) return false;
  // Volts at the two ends of the DAC range must bracket 0 V (within half a
  // code), or the "0 V" output would not be 0 V.
  float v0 = c.cal_volts_a + (0.0f - static_cast<float>(c.cal_code_a)) * slope;
  float v1 = c.cal_volts_a + (static_cast<float>(kDacMaxCode) - static_cast<float>(c.cal_code_a)) * slope;
  float lo = v0 < v1 ? v0 : v1;
  float hi = v0 < v1 ? v1 : v0;
  float half = 0.5f * mag;
  return lo <= half && hi >= -half;
}

float OutputStage::code_float_(float volts) const { return volts * inv_slope_ + code_at_0v_; }

float OutputStage::volts_for(uint16_t code) const {
  return static_cast<float>(code) * slope_v_ + volts_at_code0_;
}

void OutputStage::configure(const OutputConfig& in) {
  OutputConfig c = calibration_valid(in) ? in : default_config_();
  code_a_ = static_cast<float>(c.cal_code_a);
  volts_a_ = c.cal_volts_a;
  slope_v_ = (c.cal_volts_b - c.cal_volts_a) /
             (static_cast<float>(c.cal_code_b) - static_cast<float>(c.cal_code_a));
  inv_slope_ = 1.0f / slope_v_;
  // Intercepts, so the tick's maps are one multiply and one add each.
  code_at_0v_ = code_a_ - volts_a_ * inv_slope_;
  volts_at_code0_ = volts_a_ - code_a_ * slope_v_;
  limit_v_ = c.limit_v < kHardLimitV ? c.limit_v : kHardLimitV;
  limit_bits_ = float_bits(limit_v_);

  zero_code_ = static_cast<uint16_t>(clamp_code(round_to_int(code_float_(0.0f))));

  // Codes of -limit and +limit; with a negative slope they swap.
  float ca = code_float_(-limit_v_);
  float cb = code_float_(limit_v_);
  float cmin = ca < cb ? ca : cb;
  float cmax = ca < cb ? cb : ca;
  // Round inward, then verify by evaluation and step inward while a code's
  // volts exceed the limit (float rounding at the boundary).
  int32_t lo = round_to_int(cmin);
  if (static_cast<float>(lo) < cmin) ++lo;
  int32_t hi = round_to_int(cmax);
  if (static_cast<float>(hi) > cmax) --hi;
  lo = clamp_code(lo);
  hi = clamp_code(hi);
  while (lo <= hi && abs_f(volts_for(static_cast<uint16_t>(lo))) > limit_v_) ++lo;
  while (hi >= lo && abs_f(volts_for(static_cast<uint16_t>(hi))) > limit_v_) --hi;
  if (lo > hi) {
    // Limit below half a code step: only the 0 V code remains (its volts are
    // within half a step of 0, and a valid step is <= 0.1 V).
    lo = hi = zero_code_;
  }
  lo_code_ = static_cast<uint16_t>(lo);
  hi_code_ = static_cast<uint16_t>(hi);
  if (zero_code_ < lo_code_) zero_code_ = lo_code_;
  if (zero_code_ > hi_code_) zero_code_ = hi_code_;
}

uint16_t OutputStage::code_for(float volts, float* applied_v) const {
  // NaN -> 0 V and the +-limit clamp on the bit pattern: for IEEE floats the
  // magnitude bits order like the magnitudes (inf included), and integer
  // compares are free where float compares are library calls.
  uint32_t bits = float_bits(volts);
  uint32_t mag = bits & 0x7fffffffu;
  float v = volts;
  if (mag > 0x7f800000u) {
    v = 0.0f;
  } else if (mag > limit_bits_) {
    v = (bits >> 31) ? -limit_v_ : limit_v_;
  }
  // |v| <= 3 V keeps code_f within a valid calibration's reach; clamping it
  // to [-1, 4096] first makes the biased truncation below a floor(x + 0.5).
  float code_f = code_float_(v);
  if (code_f < -1.0f) code_f = -1.0f;
  if (code_f > 4096.0f) code_f = 4096.0f;
  int32_t code = static_cast<int32_t>(code_f + 1.5f) - 1;
  if (code < lo_code_) code = lo_code_;
  if (code > hi_code_) code = hi_code_;
  uint16_t out = static_cast<uint16_t>(code);
  if (applied_v) *applied_v = volts_for(out);
  return out;
}

}  // namespace meeso
