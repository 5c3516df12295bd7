// The Board of native builds (tests, the C ABI, the QEMU scenario runner): a
// simulated clock, the emulated I2C bus with the MLX90393 emulator attached
// (reached through the same bus-clear recovery policy as the Due's TWI,
// src/due/i2c_master.h), and a three-stage TX model standing in for the link:
//
//   firmware --tx_write--> device FIFO --> serial driver --link (bytes per tick)--> host pipe
//
// The device FIFO is the Due board layer's TX ring: tx_space() is its free
// room, so when the link is slow or the host stops reading it fills and the
// firmware drops telemetry, exactly as on the board. The serial driver stage
// is what the Arduino core holds after the board handed bytes over (the
// 128-byte UART ring, or a USB IN bank): bytes there have left the firmware
// but not the chip, and an MCU reset loses them. No heap: fixed arrays only.
#ifndef MEESO_NATIVE_NATIVE_BOARD_H
#define MEESO_NATIVE_NATIVE_BOARD_H

#include <stddef.h>
#include <stdint.h>

#include "../src/due/i2c_master.h"
#include "board.h"
#include "flash_emul.h"
#include "i2c_emul_bus.h"
#include "loopback_emul.h"
#include "mlx90393_emul.h"
#include "sim_clock.h"

namespace meeso {

// A fixed-capacity byte ring.
template <uint32_t N>
class ByteRing {
 public:
  ByteRing() : head_(0), tail_(0) {}
  uint32_t size() const { return head_ - tail_; }
  uint32_t space() const { return N - size(); }
  void clear() { head_ = tail_ = 0; }
  uint32_t write(const uint8_t* p, uint32_t n) {
    if (n > space()) n = space();
    for (uint32_t i = 0; i < n; ++i) buf_[(head_ + i) % N] = p[i];
    head_ += n;
    return n;
  }
  uint32_t read(uint8_t* p, uint32_t n) {
    if (n > size()) n = size();
    for (uint32_t i = 0; i < n; ++i) p[i] = buf_[(tail_ + i) % N];
    tail_ += n;
    return n;
  }

 private:
  uint8_t buf_[N];
  uint32_t head_;
  uint32_t tail_;
};

// The native stand-in for the Due's TWI port (due_twi.h): transfers go to the
// emulated bus, and detach/attach hand its lines to the bus clear and back.
class EmulTwiPort {
 public:
  explicit EmulTwiPort(I2cEmulBus& bus) : bus_(bus), attached_(true) {}
  I2cStatus raw_transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx, uint8_t rx_len) {
    if (!attached_) return I2cStatus::kBusError;
    return bus_.transfer(addr7, tx, tx_len, rx, rx_len);
  }
  void detach() { attached_ = false; }
  void attach() { attached_ = true; }
  due::I2cLines& lines() { return bus_; }

 private:
  I2cEmulBus& bus_;
  bool attached_;
};

class NativeBoard : public Board {
 public:
  static const uint32_t kDeviceFifoBytes = 512;   // about the Due board layer's TX ring
  static const uint32_t kDriverBytes = 128;       // the core's UART TX ring (SERIAL_BUFFER_SIZE)
  static const uint32_t kHostPipeBytes = 65536;   // what an OS tty buffer holds
  static const uint32_t kUnlimitedBytesPerS = 10000000u;
  // Default sensor noise, RMS per axis. The datasheet facts we use give no noise figure;
  // 1 uT is about one LSB at the default 5 mT range, enough that a still
  // field is not mistaken for stale data.
  static const float kDefaultNoiseUt;

  explicit NativeBoard(uint64_t seed = 1);

  // Board
  uint64_t now_us() { return clock_.now_us(); }
  I2cBus& sensor_bus() { return master_; }
  uint32_t tx_space() { return device_fifo_.space(); }
  uint32_t tx_write(const uint8_t* data, uint32_t len);
  uint32_t link_bytes_per_s();
  void set_amp_enable(bool on);
  uint32_t last_tick_us() { return 0; }  // no cycle counter here
  uint32_t boot_id() { return boot_id_; }
  void request_reset() { reset_requested_ = true; }
  const char* port_name() { return "pipe"; }
  // The calibration pages: kept across new_boot() (a reset keeps the flash).
  FlashPages* cal_flash() { return &flash_; }
  uint16_t loopback_code() { return loopback_.read_code(); }

  // Native side.
  SimClock& clock() { return clock_; }
  const SimClock& clock() const { return clock_; }
  I2cEmulBus& bus() { return bus_; }
  due::ClearingI2cMaster<EmulTwiPort>& master() { return master_; }
  Mlx90393Emul& sensor() { return sensor_; }
  EmulFlash& flash() { return flash_; }
  LoopbackEmul& loopback() { return loopback_; }  // the output chain's read-back model
  const LoopbackEmul& loopback() const { return loopback_; }
  // bytes_per_tick 0 = unlimited; host_reading false = the link stalls.
  void set_link(uint32_t bytes_per_tick, bool host_reading);
  void begin_tick();  // a new tick's link budget
  void move_bytes();  // device FIFO -> host pipe, as far as the link allows
  size_t host_read(uint8_t* buf, size_t cap);
  uint32_t host_pending() const { return host_pipe_.size(); }
  uint32_t device_pending() const { return device_fifo_.size(); }
  uint32_t driver_pending() const { return driver_.size(); }  // handed to the core, not yet sent
  bool amp_enable() const { return amp_on_; }
  uint32_t amp_changes() const { return amp_changes_; }
  bool take_reset_request();
  // A device reset: a new boot id; what sat in the device FIFO and in the
  // serial driver is lost; the sensor bus is cleared and re-armed as the
  // Due's setup() does (a target may still hold SDA from before the reset).
  void new_boot();
  uint32_t boots() const { return boots_; }

 private:
  SimClock clock_;
  I2cEmulBus bus_;
  EmulTwiPort port_;
  due::ClearingI2cMaster<EmulTwiPort> master_;
  Mlx90393Emul sensor_;
  EmulFlash flash_;
  LoopbackEmul loopback_;
  ByteRing<kDeviceFifoBytes> device_fifo_;
  ByteRing<kDriverBytes> driver_;
  ByteRing<kHostPipeBytes> host_pipe_;
  uint64_t seed_;
  uint32_t boots_;
  uint32_t boot_id_;
  uint32_t bytes_per_tick_;
  uint32_t budget_;
  bool host_reading_;
  bool amp_on_;
  uint32_t amp_changes_;
  bool reset_requested_;
};

}  // namespace meeso

#endif  // MEESO_NATIVE_NATIVE_BOARD_H
