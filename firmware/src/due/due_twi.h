// I2C master on the Due's TWI1 (pins 20 SDA / 21 SCL, the `Wire` pins) driven
// directly through the peripheral registers. Why not Wire: its "timeouts" are
// loop counts, not time (docs/reference/due.md §3), it cannot be used from the tick ISR
// while loop() uses it, it blocks for unknown times on a stuck bus, and it has
// no bus clear. Here every transaction is bounded by the DWT cycle counter,
// and the recovery policy (i2c_master.h) clears the bus at begin() and after
// every timeout.
#ifndef MEESO_DUE_TWI_H
#define MEESO_DUE_TWI_H

#include <stdint.h>

#include "../core/i2c_bus.h"
#include "i2c_bus_clear.h"
#include "i2c_master.h"

namespace meeso {
namespace due {

// SDA/SCL as open-drain PIO lines while the TWI is detached (bus clear).
class DuePioLines : public I2cLines {
 public:
  void take();     // PIO controls both pins: open drain, released
  void give_back();  // both pins back to the TWI peripheral
  void set_scl(bool release) override;
  void set_sda(bool release) override;
  bool sda_high() override;
  void wait_half_bit() override;
};

// The raw TWI1 master: one bounded transaction, no recovery of its own.
class DueTwiPort {
 public:
  // Longest legitimate transaction (MLX90393 RM of X+Y: 2 + 6 bytes, ~180 us
  // at 400 kHz, docs/reference/mlx90393.md §7) times ~3. Kept well under the 1 ms tick so a stuck
  // bus still lets the tick finish and put 0 V on the DAC at the next edge.
  static const uint32_t kTimeoutUs = 600;

  I2cStatus raw_transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                         uint8_t rx_len);
  // Peripheral reset and the pins handed to the PIO, released.
  void detach();
  // Clock on, pins routed to TWI1, master mode at 400 kHz.
  void attach();
  I2cLines& lines() { return lines_; }
  uint32_t timeouts() const { return timeouts_; }

 private:
  I2cStatus write_phase(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint32_t t0);
  I2cStatus read_phase(uint8_t addr7, uint8_t* rx, uint8_t rx_len, uint32_t t0);
  // Waits for any bit of mask in TWI_SR; NACK/ARBLST end the wait early.
  I2cStatus wait_status(uint32_t mask, uint32_t t0);
  DuePioLines lines_;
  uint32_t timeouts_ = 0;
};

typedef ClearingI2cMaster<DueTwiPort> DueTwiBus;

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_TWI_H
