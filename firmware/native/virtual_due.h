// One "virtual Arduino Due": the native board + the unmodified firmware + the
// tick loop the Due runs in hardware. Per tick: the clock advances 1 ms, the
// DAC takes the code computed in the previous tick (the edge), tick() runs,
// then service() and the link move bytes. Used by the C ABI, the C++ tests,
// the fuzzer and the native half of the QEMU comparison. No heap.
#ifndef MEESO_NATIVE_VIRTUAL_DUE_H
#define MEESO_NATIVE_VIRTUAL_DUE_H

#include <stddef.h>
#include <stdint.h>

#include "firmware.h"
#include "native_board.h"

namespace meeso {

class VirtualDue {
 public:
  explicit VirtualDue(uint64_t seed = 1);

  void step();            // one tick
  void step(uint32_t n);  // n ticks
  void service();         // background only, time stands still
  void reset();           // the reset button: firmware back to boot, sensor keeps power

  // The true field at the sensor (sensor frame) at the end of the coming tick.
  void set_field_ut(float bx_ut, float by_ut, float bz_ut);
  size_t rx_write(const uint8_t* data, size_t n);
  size_t tx_read(uint8_t* buf, size_t cap);
  size_t rx_space() const { return fw_.rx_space(); }
  // The amplifier-enable line as the firmware drove it through the board.
  bool amp_enabled() const { return board_.amp_enable(); }

  uint16_t dac_code() const { return dac_code_; }  // on DAC0 since the last edge
  float v_out() const { return fw_.v_out_for(dac_code_); }
  // The output chain's model (native/loopback_emul.h): volts at the IPMC
  // terminals for the code on DAC0, with the amplifier faults applied.
  float ipmc_volts() const { return board_.loopback().terminal_v(); }
  uint64_t now_us() const { return board_.clock().now_us(); }
  uint32_t resets() const { return resets_; }

  NativeBoard& board() { return board_; }
  Firmware& fw() { return fw_; }
  const Firmware& fw() const { return fw_; }
  Mlx90393Emul& sensor() { return board_.sensor(); }
  I2cEmulBus& bus() { return board_.bus(); }

 private:
  void after_service_();

  NativeBoard board_;
  Firmware fw_;
  uint16_t dac_code_;
  uint32_t resets_;
  // `reset` waits until its reply has left the board ring and the serial
  // driver (reset_gate.h), at most 20 ms if the host stopped reading.
  bool reset_pending_;
  uint32_t reset_wait_ticks_;
};

}  // namespace meeso

#endif  // MEESO_NATIVE_VIRTUAL_DUE_H
