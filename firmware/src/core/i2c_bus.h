// Abstract I2C master bus: the only way the sensor driver reaches hardware.
// The Due board layer implements it on the TWI peripheral; the native build
// implements it with an emulated bus that routes to register-level device
// emulators (and can inject bus faults). Keeping the driver on this seam is
// what lets one driver run on the Due, natively and under QEMU.
#ifndef MEESO_CORE_I2C_BUS_H
#define MEESO_CORE_I2C_BUS_H

#include <stdint.h>

namespace meeso {

enum class I2cStatus : uint8_t {
  kOk = 0,
  kNak = 1,       // address or data byte not acknowledged (device absent/unplugged)
  kTimeout = 2,   // the transaction did not finish within the bus's time bound (stuck bus)
  kBusError = 3,  // arbitration lost / protocol error reported by the peripheral
};

class I2cBus {
 public:
  // One complete transaction: write tx_len bytes to addr7, then (if rx_len > 0)
  // read rx_len bytes from addr7. A STOP separates the phases (the Due's Wire
  // cannot issue a repeated start, and the MLX90393 accepts either). Must return
  // within a bounded time whatever the bus does.
  virtual I2cStatus transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                             uint8_t rx_len) = 0;

 protected:
  ~I2cBus() {}
};

}  // namespace meeso

#endif  // MEESO_CORE_I2C_BUS_H
