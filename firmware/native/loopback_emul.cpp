#include "loopback_emul.h"

#include "loopback.h"
#include "meeso_native.h"
#include "splitmix64.h"

namespace meeso {

const float LoopbackEmul::kDacMinV = 0.55f;
const float LoopbackEmul::kDacSpanV = 2.2f;
const float LoopbackEmul::kStageGain = 6.0f / 2.2f;
const float LoopbackEmul::kStageMidV = 1.65f;
const float LoopbackEmul::kNoiseLsb = 1.0f;
const float LoopbackEmul::kGainFault = 1.10f;
const float LoopbackEmul::kOffsetFaultV = 0.15f;

LoopbackEmul::LoopbackEmul(uint64_t seed)
    : dac_code_(0),
      amp_on_(false),
      open_(false),
      gain_fault_(false),
      offset_fault_(false),
      rng_(seed ^ 0x6C6F6F706261636Bull) {}

void LoopbackEmul::set_output(uint16_t dac_code, bool amp_on) {
  dac_code_ = dac_code;
  amp_on_ = amp_on;
}

float LoopbackEmul::terminal_v() const {
  if (!amp_on_) return 0.0f;
  const float dac_v = kDacMinV + kDacSpanV * static_cast<float>(dac_code_) / 4095.0f;
  const float gain = gain_fault_ ? kStageGain * kGainFault : kStageGain;
  return gain * (dac_v - kStageMidV) + (offset_fault_ ? kOffsetFaultV : 0.0f);
}

float LoopbackEmul::noise_lsb_() {
  // The sum of four uniforms is close enough to Gaussian (variance 4/12 per
  // unit width, scaled to kNoiseLsb RMS).
  float s = 0.0f;
  for (int i = 0; i < 4; ++i) {
    const uint64_t z = splitmix64_next(&rng_);
    s += static_cast<float>(z >> 40) * (1.0f / 16777216.0f) - 0.5f;
  }
  return s * kNoiseLsb * 1.7320508f;  // sqrt(3): 4 uniforms have RMS 1/sqrt(3)
}

uint16_t LoopbackEmul::read_code() {
  // An open wire leaves the node at its bias: the reading of 0 V.
  const float v = open_ ? 0.0f : terminal_v();
  const float node_v = loopback_mid_v() + loopback_gain() * v;
  const float code = node_v * (static_cast<float>(kLoopbackAdcCounts) / kLoopbackAdcRefV) + noise_lsb_();
  if (!(code > 0.0f)) return 0;
  if (code >= 4095.0f) return 4095;
  return static_cast<uint16_t>(code + 0.5f);
}

bool LoopbackEmul::set_fault(int fault, bool active) {
  switch (fault) {
    case MEESO_FAULT_LOOP_OPEN:
      open_ = active;
      return true;
    case MEESO_FAULT_AMP_GAIN:
      gain_fault_ = active;
      return true;
    case MEESO_FAULT_AMP_OFFSET:
      offset_fault_ = active;
      return true;
    default:
      return false;
  }
}

}  // namespace meeso
