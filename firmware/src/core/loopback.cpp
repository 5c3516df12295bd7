#include "loopback.h"

namespace meeso {

namespace {
// The node: r_in from the IPMC terminal, r_up to 3.3 V (the same rail as
// ADVREF, so the bias is ratiometric), r_down to ground. With conductances
// g = 1/r: V_node = (g_in V + g_up V_ref) / (g_in + g_up + g_down).
float g_sum_over_g_in() {
  return 1.0f + kLoopbackRInOhm / kLoopbackRUpOhm + kLoopbackRInOhm / kLoopbackRDownOhm;
}
}  // namespace

float loopback_gain() { return 1.0f / g_sum_over_g_in(); }

float loopback_mid_v() { return kLoopbackAdcRefV * (kLoopbackRInOhm / kLoopbackRUpOhm) / g_sum_over_g_in(); }

float loopback_volts_for_code(float code) {
  const float node_v = code * (kLoopbackAdcRefV / static_cast<float>(kLoopbackAdcCounts));
  // V = V_node (g_sum / g_in) - V_ref (g_up / g_in)
  return node_v * g_sum_over_g_in() - kLoopbackAdcRefV * (kLoopbackRInOhm / kLoopbackRUpOhm);
}

void LoopbackMeter::reset() {
  sum_ = 0;
  n_ = 0;
  for (int i = 0; i < 2; ++i) {
    done_[i].sum_codes = 0;
    done_[i].count = 0;
    done_[i].end_tick = 0;
  }
  latest_ = kNone;
}

void LoopbackMeter::on_tick(uint16_t code, uint32_t tick) {
  if (code >= kLoopbackAdcCounts) {  // kNoLoopbackCode, or not a 12-bit code
    sum_ = 0;
    n_ = 0;
    return;
  }
  sum_ += code;
  if (++n_ < kLoopbackBlockTicks) return;
  const uint8_t slot = latest_ == 0 ? 1 : 0;
  done_[slot].sum_codes = sum_;
  done_[slot].count = n_;
  done_[slot].end_tick = tick;
  __atomic_signal_fence(__ATOMIC_SEQ_CST);  // the slot before the flag, as the ISR is seen
  latest_ = slot;
  sum_ = 0;
  n_ = 0;
}

bool LoopbackMeter::latest(LoopbackBlock* out) const {
  const uint8_t slot = latest_;
  if (slot == kNone) return false;
  *out = done_[slot];
  return true;
}

}  // namespace meeso
