// The output read-back: the volts at the IPMC terminals, through the divider
// of docs/firmware.md ("Output self-test") into a 12-bit ADC code that the
// board hands the tick once per tick (Board::loopback_code()). The tick adds
// the codes into blocks of kLoopbackBlockTicks; the `loopback` command reports
// the latest complete block, converted back to volts at the IPMC with the
// divider constants of the contract ([loopback]). Nothing here drives the
// output: the self-test that steps it is the host's (meeso selftest).
#ifndef MEESO_CORE_LOOPBACK_H
#define MEESO_CORE_LOOPBACK_H

#include <stdint.h>

#include "contract_gen.h"

namespace meeso {

// A board without the read-back (or before its first conversion) says so.
static const uint16_t kNoLoopbackCode = 0xFFFFu;

struct LoopbackBlock {
  uint32_t sum_codes;  // sum of `count` ADC codes
  uint32_t count;      // readings in the block (0: no block yet)
  uint32_t end_tick;   // the tick count of its last reading
};

// Node volts per volt at the IPMC (the divider's k) and the node volts at 0 V.
float loopback_gain();
float loopback_mid_v();
// The divider's inverse: volts at the IPMC for a (mean) ADC code.
float loopback_volts_for_code(float code);

class LoopbackMeter {
 public:
  LoopbackMeter() { reset(); }
  void reset();
  // Tick side: one reading; kNoLoopbackCode (or a code above 12 bits)
  // restarts the block, so a block only ever holds valid readings.
  void on_tick(uint16_t code, uint32_t tick);
  // Service side: the latest complete block; false when there is none.
  bool latest(LoopbackBlock* out) const;

 private:
  uint32_t sum_;
  uint32_t n_;
  // Two slots: the tick fills the one service is not told about, then flips
  // latest_; a copy in service() is torn only if it takes a whole block (64 ms).
  LoopbackBlock done_[2];
  volatile uint8_t latest_;  // index into done_, or kNone
  static const uint8_t kNone = 0xFFu;
};

}  // namespace meeso

#endif  // MEESO_CORE_LOOPBACK_H
