// Volts at the IPMC <-> 12-bit DAC0 codes, through the two-point calibration
// of the DAC0 -> LM675 chain (default: code 0 -> -3 V, 4095 -> +3 V, i.e. the
// DAC's 0.55-2.75 V swing through the stage).
//
// The hard limit: whatever the command, limit or calibration, the code handed
// to the DAC lies in [min_code(), max_code()], the codes whose calibrated volts
// are within +-min(limit_v, 3 V) (rounded inward, checked by evaluating them),
// so rounding or a steep or inverted calibration can never exceed 3 V.
// NaN commands give the 0 V code.
#ifndef MEESO_CORE_OUTPUT_STAGE_H
#define MEESO_CORE_OUTPUT_STAGE_H

#include <stdint.h>

#include "config.h"

namespace meeso {

static const uint16_t kDacMaxCode = 4095;

class OutputStage {
 public:
  // Slope bounds of a usable calibration, volts per code. Below the minimum
  // the chain is effectively disconnected; above the maximum one code step
  // would be a large fraction of the 3 V budget.
  static const float kMinSlopeVPerCode;  // 1e-4 (0.1 mV/code)
  static const float kMaxSlopeVPerCode;  // 0.1

  OutputStage();  // default calibration

  // Rejects: codes > 4095 or equal; non-finite volts; |slope| outside
  // [kMinSlopeVPerCode, kMaxSlopeVPerCode]; 0 V not reachable within the
  // 0..4095 code range (the 0 V code must really be ~0 V: it is the boot
  // and fault output); non-finite or negative limit_v.
  static bool calibration_valid(const OutputConfig& c);
  // Only called with a valid calibration; an invalid one falls back to the
  // default calibration (never to an unclamped state).
  void configure(const OutputConfig& c);
  // Clamped code for the commanded volts; *applied_v (may be null) = the
  // volts that code produces under the calibration.
  uint16_t code_for(float volts, float* applied_v) const;
  float volts_for(uint16_t code) const;
  uint16_t zero_code() const { return zero_code_; }
  uint16_t min_code() const { return lo_code_; }
  uint16_t max_code() const { return hi_code_; }
  float limit_v() const { return limit_v_; }

 private:
  static OutputConfig default_config_();
  float code_float_(float volts) const;

  float code_a_;        // calibration point A, as float
  float volts_a_;
  float slope_v_;       // volts per code
  float inv_slope_;     // codes per volt
  float code_at_0v_;    // code_float_(0)
  float volts_at_code0_;
  float limit_v_;       // min(limit_v, 3)
  uint32_t limit_bits_; // its bit pattern
  uint16_t zero_code_;  // nearest code to 0 V
  uint16_t lo_code_;    // allowed code interval
  uint16_t hi_code_;
};

}  // namespace meeso

#endif  // MEESO_CORE_OUTPUT_STAGE_H
