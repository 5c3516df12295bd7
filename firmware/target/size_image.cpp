// The image whose arm-none-eabi-size gives the core's flash and static RAM:
// the portable core (Firmware and everything it pulls in), this minimal board
// stub, the startup code/vector table of startup.cpp, the semihosting calls
// it reports faults with, and the libgcc soft-float / newlib-nano routines the
// core calls. No emulator, no scenario code. Built a second time with
// MEESO_SIZE_BASELINE (no Firmware) so run.sh can print the core's share.
#include <stdint.h>

#ifndef MEESO_SIZE_BASELINE
#include "firmware.h"
#endif

namespace {

#ifndef MEESO_SIZE_BASELINE
// Every transaction NAKs: enough for the driver to link all its paths.
class NakBus : public meeso::I2cBus {
 public:
  meeso::I2cStatus transfer(uint8_t, const uint8_t*, uint8_t, uint8_t*, uint8_t) override {
    return meeso::I2cStatus::kNak;
  }
};

class StubBoard : public meeso::Board {
 public:
  uint64_t now_us() override { return t_us; }
  meeso::I2cBus& sensor_bus() override { return bus; }
  uint32_t tx_space() override { return 64; }
  uint32_t tx_write(const uint8_t*, uint32_t len) override { return len; }
  uint32_t link_bytes_per_s() override { return 100000; }
  void set_amp_enable(bool) override {}
  uint32_t last_tick_us() override { return 0; }
  uint32_t boot_id() override { return 1; }
  void request_reset() override {}
  uint64_t t_us = 0;
  NakBus bus;
};

StubBoard g_board;
meeso::Firmware g_fw(g_board);
#endif

// Bytes "from the host", so the RX path and the protocol are linked in.
volatile uint8_t g_rx = 0;
volatile uint32_t g_sink = 0;

}  // namespace

int main() {
#ifndef MEESO_SIZE_BASELINE
  g_fw.begin();
  for (uint32_t i = 0; i < 3; ++i) {
    g_board.t_us += 1000;
    g_fw.tick();
    g_fw.rx_push(g_rx);
    g_fw.service();
    g_sink = g_sink + g_fw.next_dac_code();
  }
#else
  g_sink = g_sink + g_rx;
#endif
  return static_cast<int>(g_sink & 1u);
}
