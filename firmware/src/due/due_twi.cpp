#include "due_twi.h"

#include <Arduino.h>

#include "due_dwt.h"

namespace meeso {
namespace due {

namespace {

Twi* const kTwi = WIRE_INTERFACE;  // TWI1 = pins 20/21 (variant.h)

// Asymmetric 400 kHz clock: the symmetric divider the core uses gives a
// 1.25 us low time, under Fast mode's 1.3 us minimum (docs/reference/due.md §3). Low =
// (106 + 4) / 84 MHz = 1.31 us, high = (96 + 4) / 84 MHz = 1.19 us, period
// 210 cycles = 400 kHz.
const uint32_t kCwgr = TWI_CWGR_CLDIV(106) | TWI_CWGR_CHDIV(96) | TWI_CWGR_CKDIV(0);

void route_pin(uint32_t pin) {
  const PinDescription& d = g_APinDescription[pin];
  PIO_Configure(d.pPort, d.ulPinType, d.ulPin, d.ulPinConfiguration);
}

void arm_master() {
  kTwi->TWI_CR = TWI_CR_SWRST;
  (void)kTwi->TWI_RHR;
  kTwi->TWI_CR = TWI_CR_SVDIS | TWI_CR_MSDIS;
  kTwi->TWI_CWGR = kCwgr;
  kTwi->TWI_CR = TWI_CR_MSEN;
}

}  // namespace

void DueTwiBus::begin() {
  pmc_enable_periph_clk(WIRE_INTERFACE_ID);
  route_pin(PIN_WIRE_SDA);
  route_pin(PIN_WIRE_SCL);
  arm_master();
}

void DueTwiBus::recover() {
  ++timeouts_;
  arm_master();
}

I2cStatus DueTwiBus::wait_status(uint32_t mask, uint32_t t0, uint32_t* sr_out) {
  const uint32_t limit = kTimeoutUs * kCyclesPerUs;
  for (;;) {
    // NACK and ARBLST clear on read: every read of TWI_SR is inspected.
    const uint32_t sr = kTwi->TWI_SR;
    if (sr_out != 0) *sr_out = sr;
    if (sr & TWI_SR_NACK) return I2cStatus::kNak;
    if (sr & TWI_SR_ARBLST) return I2cStatus::kBusError;
    if (sr & mask) return I2cStatus::kOk;
    if (dwt_cycles() - t0 > limit) {
      recover();
      return I2cStatus::kTimeout;
    }
  }
}

I2cStatus DueTwiBus::write_phase(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint32_t t0) {
  kTwi->TWI_MMR = TWI_MMR_DADR(addr7);  // write direction, no internal address
  kTwi->TWI_IADR = 0;
  for (uint8_t i = 0; i < tx_len; ++i) {
    // Loading THR starts the transfer (START + address) for the first byte.
    kTwi->TWI_THR = tx[i];
    const I2cStatus s = wait_status(TWI_SR_TXRDY, t0, 0);
    if (s != I2cStatus::kOk) {
      if (s != I2cStatus::kTimeout) (void)wait_status(TWI_SR_TXCOMP, t0, 0);
      return s;
    }
  }
  kTwi->TWI_CR = TWI_CR_STOP;
  return wait_status(TWI_SR_TXCOMP, t0, 0);
}

I2cStatus DueTwiBus::read_phase(uint8_t addr7, uint8_t* rx, uint8_t rx_len, uint32_t t0) {
  kTwi->TWI_MMR = TWI_MMR_DADR(addr7) | TWI_MMR_MREAD;
  kTwi->TWI_IADR = 0;
  // The peripheral NACKs the byte during which STOP is requested, so STOP goes
  // with START for one byte, and before the last byte otherwise.
  kTwi->TWI_CR = (rx_len == 1) ? (TWI_CR_START | TWI_CR_STOP) : TWI_CR_START;
  for (uint8_t i = 0; i < rx_len; ++i) {
    if (i + 1 == rx_len && rx_len > 1) kTwi->TWI_CR = TWI_CR_STOP;
    const I2cStatus s = wait_status(TWI_SR_RXRDY, t0, 0);
    if (s != I2cStatus::kOk) {
      if (s != I2cStatus::kTimeout) (void)wait_status(TWI_SR_TXCOMP, t0, 0);
      return s;
    }
    rx[i] = static_cast<uint8_t>(kTwi->TWI_RHR);
  }
  return wait_status(TWI_SR_TXCOMP, t0, 0);
}

I2cStatus DueTwiBus::transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                              uint8_t rx_len) {
  // One bound for the whole transaction, both phases together.
  const uint32_t t0 = dwt_cycles();
  if (tx_len > 0) {
    const I2cStatus s = write_phase(addr7, tx, tx_len, t0);
    if (s != I2cStatus::kOk) return s;
  }
  if (rx_len > 0) return read_phase(addr7, rx, rx_len, t0);
  return I2cStatus::kOk;
}

}  // namespace due
}  // namespace meeso
