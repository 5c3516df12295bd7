// What the portable core needs from a board, and nothing more. The Due board
// layer (src/due) and the native board (native/) implement it; the core never
// includes a board header.
#ifndef MEESO_CORE_BOARD_H
#define MEESO_CORE_BOARD_H

#include <stdint.h>

#include "i2c_bus.h"

namespace meeso {

class FlashPages;  // cal_store.h

class Board {
 public:
  // Monotonic time in microseconds. The core samples it, never waits on it.
  virtual uint64_t now_us() = 0;
  // The bus the MLX90393 sits on.
  virtual I2cBus& sensor_bus() = 0;
  // Bytes the host link can take right now without blocking (0 when the host
  // stopped reading); write() never blocks and writes at most that many.
  virtual uint32_t tx_space() = 0;
  virtual uint32_t tx_write(const uint8_t* data, uint32_t len) = 0;
  // Sustained host-link throughput, bytes per second, used to cap the
  // telemetry rate on slow links (the programming port's UART).
  virtual uint32_t link_bytes_per_s() = 0;
  // Drives the optional amplifier-enable line (a relay or analog switch that
  // disconnects the IPMC); false at boot and on every fault.
  virtual void set_amp_enable(bool on) = 0;
  // Measured compute time of the previous tick, in microseconds (DWT on the
  // Due); 0 where the board cannot measure it.
  virtual uint32_t last_tick_us() = 0;
  // A per-boot identifier (TRNG on the Due, seeded on native builds).
  virtual uint32_t boot_id() = 0;
  // Asks the board to reset the MCU at the next safe point (protocol `reset`).
  virtual void request_reset() = 0;
  // Which host link this is, as `id` reports it: "usb" (the Due's native
  // port), "uart" (the programming port) or "pipe" (native builds).
  virtual const char* port_name() { return "pipe"; }
  // The two flash pages the calibration is saved in (cal_store.h), or NULL
  // on a board without them: boot then uses the defaults and `save` is refused.
  virtual FlashPages* cal_flash() { return 0; }
  // The output read-back (docs/firmware.md, "Output self-test"): the latest
  // 12-bit ADC code of the divider on the amplifier output, already converted
  // (the tick reads it, never waits for it); 0xFFFF (kNoLoopbackCode) where
  // the board has no read-back.
  virtual uint16_t loopback_code() { return 0xFFFFu; }

 protected:
  ~Board() {}
};

}  // namespace meeso

#endif  // MEESO_CORE_BOARD_H
