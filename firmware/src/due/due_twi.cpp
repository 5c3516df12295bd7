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
// Bus clear at 100 kHz (Standard mode, every target supports it).
const uint32_t kHalfBitCycles = 5u * kCyclesPerUs;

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

void pin_as_open_drain(uint32_t pin) {
  const PinDescription& d = g_APinDescription[pin];
  Pio* const p = d.pPort;
  p->PIO_SODR = d.ulPin;  // output latch high = released
  p->PIO_MDER = d.ulPin;  // multi-drive: the pin only ever pulls low
  p->PIO_OER = d.ulPin;
  p->PIO_PER = d.ulPin;   // the PIO, not the TWI, drives the pin now
}

void pin_level(uint32_t pin, bool release) {
  const PinDescription& d = g_APinDescription[pin];
  if (release) {
    d.pPort->PIO_SODR = d.ulPin;
  } else {
    d.pPort->PIO_CODR = d.ulPin;
  }
}

}  // namespace

void DuePioLines::take() {
  pin_as_open_drain(PIN_WIRE_SDA);
  pin_as_open_drain(PIN_WIRE_SCL);
}

void DuePioLines::give_back() {
  const PinDescription& sda = g_APinDescription[PIN_WIRE_SDA];
  const PinDescription& scl = g_APinDescription[PIN_WIRE_SCL];
  sda.pPort->PIO_MDDR = sda.ulPin;
  scl.pPort->PIO_MDDR = scl.ulPin;
  route_pin(PIN_WIRE_SDA);
  route_pin(PIN_WIRE_SCL);
}

void DuePioLines::set_scl(bool release) { pin_level(PIN_WIRE_SCL, release); }

void DuePioLines::set_sda(bool release) { pin_level(PIN_WIRE_SDA, release); }

bool DuePioLines::sda_high() {
  const PinDescription& d = g_APinDescription[PIN_WIRE_SDA];
  return (d.pPort->PIO_PDSR & d.ulPin) != 0;
}

void DuePioLines::wait_half_bit() {
  const uint32_t t0 = dwt_cycles();
  while (dwt_cycles() - t0 < kHalfBitCycles) {
  }
}

void DueTwiPort::detach() {
  pmc_enable_periph_clk(WIRE_INTERFACE_ID);
  kTwi->TWI_CR = TWI_CR_SWRST;  // abandon whatever transfer was under way
  (void)kTwi->TWI_RHR;
  lines_.take();
}

void DueTwiPort::attach() {
  pmc_enable_periph_clk(WIRE_INTERFACE_ID);
  lines_.give_back();
  arm_master();
}

I2cStatus DueTwiPort::wait_status(uint32_t mask, uint32_t t0) {
  const uint32_t limit = kTimeoutUs * kCyclesPerUs;
  for (;;) {
    // NACK and ARBLST clear on read: every read of TWI_SR is inspected.
    const uint32_t sr = kTwi->TWI_SR;
    if (sr & TWI_SR_NACK) return I2cStatus::kNak;
    if (sr & TWI_SR_ARBLST) return I2cStatus::kBusError;
    if (sr & mask) return I2cStatus::kOk;
    if (dwt_cycles() - t0 > limit) {
      ++timeouts_;
      return I2cStatus::kTimeout;  // the recovery policy resets and clears the bus
    }
  }
}

I2cStatus DueTwiPort::write_phase(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint32_t t0) {
  kTwi->TWI_MMR = TWI_MMR_DADR(addr7);  // write direction, no internal address
  kTwi->TWI_IADR = 0;
  for (uint8_t i = 0; i < tx_len; ++i) {
    // Loading THR starts the transfer (START + address) for the first byte.
    kTwi->TWI_THR = tx[i];
    const I2cStatus s = wait_status(TWI_SR_TXRDY, t0);
    if (s != I2cStatus::kOk) {
      if (s != I2cStatus::kTimeout) (void)wait_status(TWI_SR_TXCOMP, t0);
      return s;
    }
  }
  kTwi->TWI_CR = TWI_CR_STOP;
  return wait_status(TWI_SR_TXCOMP, t0);
}

I2cStatus DueTwiPort::read_phase(uint8_t addr7, uint8_t* rx, uint8_t rx_len, uint32_t t0) {
  kTwi->TWI_MMR = TWI_MMR_DADR(addr7) | TWI_MMR_MREAD;
  kTwi->TWI_IADR = 0;
  // The peripheral NACKs the byte during which STOP is requested, so STOP goes
  // with START for one byte, and before the last byte otherwise.
  kTwi->TWI_CR = (rx_len == 1) ? (TWI_CR_START | TWI_CR_STOP) : TWI_CR_START;
  for (uint8_t i = 0; i < rx_len; ++i) {
    if (i + 1 == rx_len && rx_len > 1) kTwi->TWI_CR = TWI_CR_STOP;
    const I2cStatus s = wait_status(TWI_SR_RXRDY, t0);
    if (s != I2cStatus::kOk) {
      if (s != I2cStatus::kTimeout) (void)wait_status(TWI_SR_TXCOMP, t0);
      return s;
    }
    rx[i] = static_cast<uint8_t>(kTwi->TWI_RHR);
  }
  return wait_status(TWI_SR_TXCOMP, t0);
}

I2cStatus DueTwiPort::raw_transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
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
