// The Arduino Due implementation of meeso::Board, plus the glue that runs the
// firmware: the TC3 tick ISR (DAC write at the edge, then Firmware::tick()),
// and loop_once() for the background (host bytes in, service(), bytes out,
// watchdog). The only place besides firmware.ino that includes Arduino headers.
#ifndef MEESO_DUE_BOARD_H
#define MEESO_DUE_BOARD_H

#include <stdint.h>

#include "../core/board.h"
#include "../core/firmware.h"
#include "due_flash.h"
#include "due_twi.h"

namespace meeso {
namespace due {

class DueBoard : public Board {
 public:
  DueBoard();

  // setup(), first thing: amplifier off, DWT on, boot id from the TRNG.
  void begin_early();
  // setup(), after Firmware::begin(): powers DACC at the firmware's 0 V code,
  // opens both serial ports and the sensor bus, then starts the 1 kHz tick.
  void start(Firmware& fw);
  // One pass of loop().
  void loop_once(Firmware& fw);

  // Board
  uint64_t now_us() override;
  I2cBus& sensor_bus() override { return twi_; }
  uint32_t tx_space() override;
  uint32_t tx_write(const uint8_t* data, uint32_t len) override;
  uint32_t link_bytes_per_s() override;
  void set_amp_enable(bool on) override;
  uint32_t last_tick_us() override { return last_tick_us_; }
  uint32_t boot_id() override { return boot_id_; }
  void request_reset() override { reset_requested_ = true; }
  // The port the host last spoke on (replies and telemetry go there).
  const char* port_name() override { return port_ == kPortUart ? "uart" : "usb"; }
  // The calibration pages in flash bank 1 (due_flash.h); `save` writes them from loop().
  FlashPages* cal_flash() override { return &cal_flash_; }
  // The last result of the free-running ADC on the read-back channel: a
  // register read, no conversion is started or waited for.
  uint16_t loopback_code() override;

  // Called from TC3_Handler only.
  void on_tick_isr();

 private:
  enum Port : uint8_t { kPortUsb = 0, kPortUart = 1 };
  // TX ring between service() and the serial drivers; both ends run in
  // loop(), so it needs no locking. Big enough for a burst of replies plus a
  // few telemetry lines while the USB bank is busy.
  static const uint32_t kTxRing = 2048;
  // At most this many host bytes per loop pass: service() runs one command
  // per call, so feeding a line at a time keeps the firmware's RX from filling.
  static const uint32_t kRxPerPass = 64;

  void pull_rx(Firmware& fw);
  void start_loopback_adc();
  void push_tx();
  void perform_reset_if_due();

  DueTwiPort twi_port_;  // before twi_, which holds a reference to it
  DueTwiBus twi_;
  DueFlashPages cal_flash_;
  Firmware* fw_;
  uint8_t tx_ring_[kTxRing];
  uint32_t tx_head_;  // next write
  uint32_t tx_tail_;  // next read
  Port port_;         // the port the host last spoke on; replies go there
  uint32_t boot_id_;
  volatile uint32_t last_tick_us_;
  volatile uint16_t next_code_;
  uint16_t zero_code_;  // the 0 V code, written before a requested reset
  volatile bool tick_ran_;
  bool reset_requested_;
  uint32_t reset_request_cycles_;
  // now_us() state: the 32-bit DWT counter extended to 64-bit microseconds.
  uint32_t clock_last_cycles_;
  uint32_t clock_rem_cycles_;
  uint64_t clock_us_;
};

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_BOARD_H
