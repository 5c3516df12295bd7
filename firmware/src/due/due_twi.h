// I2C master on the Due's TWI1 (pins 20 SDA / 21 SCL, the `Wire` pins) driven
// directly through the peripheral registers. Why not Wire: its "timeouts" are
// loop counts, not time (docs/reference/due.md §3), it cannot be used from the tick ISR
// while loop() uses it, and it blocks for unknown times on a stuck bus. Here
// every transaction is bounded by the DWT cycle counter.
#ifndef MEESO_DUE_TWI_H
#define MEESO_DUE_TWI_H

#include <stdint.h>

#include "../core/i2c_bus.h"

namespace meeso {
namespace due {

class DueTwiBus : public I2cBus {
 public:
  // Longest legitimate transaction (MLX90393 RM of X+Y: 2 + 6 bytes, ~180 us
  // at 400 kHz, docs/reference/mlx90393.md §7) times ~3. Kept well under the 1 ms tick so a stuck
  // bus still lets the tick finish and put 0 V on the DAC at the next edge.
  static const uint32_t kTimeoutUs = 600;

  // Routes PB12/PB13 to TWI1, enables its clock, master mode, 400 kHz.
  void begin();
  I2cStatus transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                     uint8_t rx_len) override;
  uint32_t timeouts() const { return timeouts_; }

 private:
  I2cStatus write_phase(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint32_t t0);
  I2cStatus read_phase(uint8_t addr7, uint8_t* rx, uint8_t rx_len, uint32_t t0);
  // Waits for any bit of mask in TWI_SR; NACK/ARBLST end the wait early.
  I2cStatus wait_status(uint32_t mask, uint32_t t0, uint32_t* sr_out);
  // After a timeout the peripheral may be mid-transfer: reset and re-arm it.
  void recover();
  uint32_t timeouts_ = 0;
};

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_TWI_H
