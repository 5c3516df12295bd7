// I2C bus clear (UM10204, the I2C-bus specification, section 3.1.16 "Bus
// clear"): a target that was interrupted in the middle of a read (a watchdog
// or programming-port reset of the master, a glitch) can still be driving
// SDA low, waiting for the clocks of the byte it was sending. Resetting the
// master's peripheral does not help: no START can be made while SDA is low.
// The cure: clock SCL (at most 9 times: 8 data bits + the acknowledge slot)
// until the target lets SDA go, then a STOP so every target's interface
// state machine starts from idle.
//
// Portable: the Due drives the pins through its PIO (due_twi.cpp); the
// native bus model (native/i2c_emul_bus.*) implements the same lines, so the
// tests run this very routine against a chip that holds SDA low.
#ifndef MEESO_DUE_I2C_BUS_CLEAR_H
#define MEESO_DUE_I2C_BUS_CLEAR_H

#include <stdint.h>

namespace meeso {
namespace due {

// Open-drain control of the two bus lines while the peripheral is detached.
class I2cLines {
 public:
  virtual void set_scl(bool release) = 0;  // true: released (pulled high); false: driven low
  virtual void set_sda(bool release) = 0;
  virtual bool sda_high() = 0;              // the line level, whoever drives it
  virtual void wait_half_bit() = 0;         // half an SCL period (5 us: 100 kHz)

 protected:
  ~I2cLines() {}
};

struct BusClearResult {
  uint8_t pulses;  // SCL pulses it took for SDA to be released
  bool sda_free;   // SDA high at the end: the bus is usable
};

static const uint8_t kBusClearMaxPulses = 9;

inline BusClearResult i2c_bus_clear(I2cLines& l) {
  BusClearResult r;
  r.pulses = 0;
  l.set_sda(true);
  l.set_scl(true);
  l.wait_half_bit();
  while (!l.sda_high() && r.pulses < kBusClearMaxPulses) {
    l.set_scl(false);
    l.wait_half_bit();
    l.set_scl(true);
    l.wait_half_bit();
    ++r.pulses;
  }
  // STOP: SDA rises while SCL is high. SCL goes low first so that pulling
  // SDA low is not read as a START.
  l.set_scl(false);
  l.wait_half_bit();
  l.set_sda(false);
  l.wait_half_bit();
  l.set_scl(true);
  l.wait_half_bit();
  l.set_sda(true);
  l.wait_half_bit();
  r.sda_free = l.sda_high();
  return r;
}

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_I2C_BUS_CLEAR_H
