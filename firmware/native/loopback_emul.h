// The output chain as the read-back sees it, for native builds: DAC0 code ->
// DAC volts -> the +-3 V amplifier stage -> (amp-enable relay) -> the IPMC
// terminals -> the read-back divider -> a 12-bit ADC code with noise and
// quantisation. Faults make the self-test fail the way a rig would: an open
// read-back wire, an amplifier with 10 % too much gain, an output offset.
//
// Provenance: DAC swing 0.55-2.75 V (docs/reference/due.md §1); stage gain
// 6/2.2 about 1.65 V, code 0 -> -3 V, 4095 -> +3 V (docs/firmware.md, wiring:
// the design value the default output calibration assumes); divider and ADC
// from the contract's [loopback] (docs/firmware.md, output self-test); ADC
// ideal apart from 1 LSB RMS noise (assumption: the SAM3X ADC's offset and
// gain errors are not modelled).
#ifndef MEESO_NATIVE_LOOPBACK_EMUL_H
#define MEESO_NATIVE_LOOPBACK_EMUL_H

#include <stdint.h>

namespace meeso {

class LoopbackEmul {
 public:
  static const float kDacMinV;     // 0.55
  static const float kDacSpanV;    // 2.2
  static const float kStageGain;   // 6 / 2.2
  static const float kStageMidV;   // 1.65
  static const float kNoiseLsb;    // 1.0 RMS
  static const float kGainFault;   // 1.10
  static const float kOffsetFaultV;  // 0.15

  explicit LoopbackEmul(uint64_t seed = 1);

  // The code on DAC0 since the last edge and the amp-enable line.
  void set_output(uint16_t dac_code, bool amp_on);
  // Volts at the IPMC terminals (0 with the relay open: nothing drives them).
  float terminal_v() const;
  // One conversion of the read-back node: noise, rounding, 0..4095.
  uint16_t read_code();
  // meeso_native_fault codes 7 (loop_open), 8 (amp_gain), 9 (amp_offset);
  // false for any other code.
  bool set_fault(int fault, bool active);

 private:
  float noise_lsb_();

  uint16_t dac_code_;
  bool amp_on_;
  bool open_;
  bool gain_fault_;
  bool offset_fault_;
  uint64_t rng_;
};

}  // namespace meeso

#endif  // MEESO_NATIVE_LOOPBACK_EMUL_H
