// When a requested `reset` may fire. Portable (no Arduino header): the Due
// board layer and the virtual Due (native/) call the same function, so the
// native tests exercise the rule the board runs.
//
// Why the serial drivers count: the bytes of the `ok reset` reply leave the
// board's own TX ring long before they leave the chip. On the programming
// port they sit in the core's 128-byte UART ring and the UART shift
// register; on the native port in a USB IN bank until the host polls it. A
// reset at "our ring is empty" throws them away and the host never sees the
// reply (docs/firmware.md, "Reset").
#ifndef MEESO_DUE_RESET_GATE_H
#define MEESO_DUE_RESET_GATE_H

#include <stdint.h>

namespace meeso {
namespace due {

// Where the reply bytes can still be.
struct TxDrainState {
  bool ring_empty;  // the board's TX ring (DueBoard::tx_ring_) is empty
  bool uart_sent;   // the core's UART ring is empty and the UART reports TXEMPTY
  bool usb_sent;    // no CDC IN bank holds unsent data (or USB is not configured)
};

// A host that stopped reading must not keep the board from resetting: the
// wait is capped. 20 ms lets a full 128-byte UART ring leave at 115200 baud
// (11.1 ms) and covers several 125 us USB microframes.
static const uint32_t kResetFlushCapUs = 20000;

inline bool reset_may_fire(const TxDrainState& s, uint32_t waited_us) {
  if (waited_us >= kResetFlushCapUs) return true;
  return s.ring_empty && s.uart_sent && s.usb_sent;
}

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_RESET_GATE_H
