// The recovery policy of the sensor bus, shared by the Due's TWI master and
// the native bus model: begin() and every failed transaction that may have
// left the bus stuck (timeout, bus error) detach the peripheral, run the bus
// clear on the bare lines (i2c_bus_clear.h) and re-arm the master. A NAK
// needs none of it: the bus is idle after a NAK.
//
// Port requirements (duck-typed, C++11, no virtual call on the hot path):
//   I2cStatus raw_transfer(addr7, tx, tx_len, rx, rx_len);  // bounded in time
//   void detach();        // peripheral off, both lines released as open-drain GPIO
//   void attach();        // lines back to the peripheral, master mode armed
//   I2cLines& lines();
#ifndef MEESO_DUE_I2C_MASTER_H
#define MEESO_DUE_I2C_MASTER_H

#include <stdint.h>

#include "../core/i2c_bus.h"
#include "i2c_bus_clear.h"

namespace meeso {
namespace due {

template <class Port>
class ClearingI2cMaster : public I2cBus {
 public:
  explicit ClearingI2cMaster(Port& port) : port_(port), recoveries_(0), clears_(0), last_pulses_(0) {}

  // At power-up / after an MCU reset: a target may still hold SDA from
  // before the reset, so the lines are cleared before the first START.
  void begin() { clear_and_attach(); }

  I2cStatus transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                     uint8_t rx_len) override {
    const I2cStatus s = port_.raw_transfer(addr7, tx, tx_len, rx, rx_len);
    if (s == I2cStatus::kTimeout || s == I2cStatus::kBusError) {
      ++recoveries_;
      clear_and_attach();
    }
    return s;
  }

  uint32_t recoveries() const { return recoveries_; }  // failed transactions that led to a clear
  uint32_t clears() const { return clears_; }          // bus clears run (begin + recoveries)
  uint8_t last_pulses() const { return last_pulses_; }

 private:
  void clear_and_attach() {
    port_.detach();
    const BusClearResult r = i2c_bus_clear(port_.lines());
    last_pulses_ = r.pulses;
    ++clears_;
    port_.attach();
  }

  Port& port_;
  uint32_t recoveries_;
  uint32_t clears_;
  uint8_t last_pulses_;
};

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_I2C_MASTER_H
