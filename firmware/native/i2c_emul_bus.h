// Emulated I2C bus: implements meeso::I2cBus by routing each transaction to
// the target emulator attached at its address. It keeps a bus time in
// nanoseconds (the simulated clock plus the byte timing of mlx90393_regs.h),
// so a target sees when each command arrives, and it can inject the
// bus-level faults a real rig shows: everything NAKed, or a stuck bus on
// which every transaction times out.
#ifndef MEESO_NATIVE_I2C_EMUL_BUS_H
#define MEESO_NATIVE_I2C_EMUL_BUS_H

#include <stdint.h>

#include "../src/due/i2c_bus_clear.h"
#include "i2c_bus.h"
#include "sim_clock.h"

namespace meeso {

// A device on the emulated bus. t_ns is bus time: for on_write the instant
// the last written byte arrived, for on_read the start of the read phase.
// Returning false NAKs the address (device absent or unpowered).
class I2cTarget {
 public:
  virtual bool on_write(const uint8_t* tx, uint8_t tx_len, uint64_t t_ns) = 0;
  virtual bool on_read(uint8_t* rx, uint8_t rx_len, uint64_t t_ns) = 0;

 protected:
  ~I2cTarget() {}
};

class I2cEmulBus : public I2cBus, public due::I2cLines {
 public:
  static const uint8_t kMaxTargets = 4;
  static const uint32_t kHalfBitNs = 5000;  // bus clear at 100 kHz

  // With a clock, a transaction starts at max(clock time, end of the previous
  // transaction); without one, at the time given by sync_us().
  explicit I2cEmulBus(const SimClock* clock = nullptr);

  bool attach(uint8_t addr7, I2cTarget* target);  // false: table full or address taken
  void detach(uint8_t addr7);

  void set_nak_all(bool on) { nak_all_ = on; }
  void set_stuck(bool on) { stuck_ = on; }
  bool nak_all() const { return nak_all_; }
  bool stuck() const { return stuck_; }
  // A target cut off in the middle of a read (the master reset, or a glitch)
  // keeps driving SDA low until it has seen `clocks` more SCL rising edges
  // (1..9: the rest of its byte and the acknowledge slot). No START can be
  // made meanwhile: every transaction times out. Nothing but SCL clocks
  // releases it -- not a reset of the master, which is what makes the bus
  // clear necessary. set_stuck() instead is a line shorted low for good.
  void hold_sda_low(uint8_t clocks) { sda_hold_clocks_ = clocks; }
  uint8_t sda_hold_clocks() const { return sda_hold_clocks_; }
  uint32_t scl_pulses() const { return scl_pulses_; }  // GPIO SCL rising edges seen
  uint32_t stops() const { return stops_; }            // GPIO STOP conditions seen

  // due::I2cLines: the two lines under GPIO control (bus clear).
  void set_scl(bool release) override;
  void set_sda(bool release) override;
  bool sda_high() override;
  void wait_half_bit() override { bus_free_ns_ = bus_now_ns() + kHalfBitNs; }
  bool lines_released() const { return scl_released_ && sda_released_; }

  void sync_us(uint64_t t_us);  // for clock-less use

  I2cStatus transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                     uint8_t rx_len) override;

  uint64_t bus_time_ns() const { return bus_free_ns_; }
  // Counters for tests.
  uint32_t transfers() const { return transfers_; }
  uint32_t naks() const { return naks_; }
  uint32_t timeouts() const { return timeouts_; }
  // The bus time at which the most recent transaction started.
  uint64_t last_start_ns() const { return last_start_ns_; }

 private:
  struct Slot {
    uint8_t addr;
    I2cTarget* target;
  };
  I2cTarget* find(uint8_t addr7) const;
  uint64_t bus_now_ns() const;
  bool sda_high_ignoring_master() const;  // no target and no short holds SDA low

  const SimClock* clock_;
  Slot slots_[kMaxTargets];
  uint64_t manual_now_ns_;
  uint64_t bus_free_ns_;
  uint64_t last_start_ns_;
  bool nak_all_;
  bool stuck_;
  uint8_t sda_hold_clocks_;
  bool scl_released_;
  bool sda_released_;
  uint32_t scl_pulses_;
  uint32_t stops_;
  uint32_t transfers_;
  uint32_t naks_;
  uint32_t timeouts_;
};

}  // namespace meeso

#endif  // MEESO_NATIVE_I2C_EMUL_BUS_H
