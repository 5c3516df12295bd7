#include "due_board.h"

#include <Arduino.h>

#include "due_dwt.h"
#include "due_pins.h"
#include "reset_gate.h"
#include "watchdog_mode.h"

// The portable watchdog word uses the bit positions of the CMSIS names.
static_assert(meeso::due::kWdtMrWdrsten == WDT_MR_WDRSTEN, "WDT_MR.WDRSTEN");
static_assert(meeso::due::kWdtMrWddbghlt == WDT_MR_WDDBGHLT, "WDT_MR.WDDBGHLT");
static_assert(meeso::due::kWdtMrWdidlehlt == WDT_MR_WDIDLEHLT, "WDT_MR.WDIDLEHLT");
static_assert(meeso::due::kWdtMrWdvMask == WDT_MR_WDV_Msk, "WDT_MR.WDV");
static_assert((meeso::due::kWdtMrWdvMask << meeso::due::kWdtMrWddShift) == WDT_MR_WDD_Msk, "WDT_MR.WDD");
static_assert(meeso::due::kTickClockHz == VARIANT_MCK / 2, "TIMER_CLOCK1 = MCK/2");
static_assert(meeso::due::kTickRc + 1 == meeso::due::kTickClockHz / 1000u, "1 ms tick");

namespace meeso {
namespace due {

namespace {

DueBoard* g_board = 0;

// Sustained rates used to cap telemetry (firmware side): the native port's
// measured line-print throughput is ~850 kB/s (docs/reference/due.md §4); half of it leaves
// room for USB scheduling. The UART carries 10 bits per byte.
const uint32_t kUsbBytesPerS = 400000;
const uint32_t kUartBytesPerS = kUartBaud / 10;
// The core's UART TX ring (RingBuffer.h, 128 bytes): empty when
// availableForWrite() reports all but the one slot a ring keeps free.
const int kUartRingBytes = SERIAL_BUFFER_SIZE;

Tc* const kTickTc = TC1;                 // block TC1 ...
const uint32_t kTickChannel = 0;         // ... channel 0 = TC3
const uint32_t kTickId = ID_TC3;
const IRQn_Type kTickIrq = TC3_IRQn;

// Interrupt priorities (4 bits, 0 = most urgent). The UART RX interrupt is
// short and the UART has a single holding register: it must preempt a tick
// that waits ~0.2 ms on I2C, or host bytes are lost. The tick preempts USB.
const uint32_t kPrioUart = 0;
const uint32_t kPrioTick = 1;
const uint32_t kPrioUsb = 2;

bool usb_bank_free() {
  // SerialUSB.write() busy-waits for TXINI and never returns if the host
  // stopped reading (docs/reference/due.md §4); write only when the IN bank is free.
  if (!USBDevice.configured()) return false;
  return (UOTGHS->UOTGHS_DEVEPTISR[CDC_TX & 0xF] & UOTGHS_DEVEPTISR_TXINI) != 0;
}

// Every byte handed to SerialUSB has been taken by the host: no CDC IN bank
// is busy (NBUSYBK = 0). TXINI alone only says one bank is free; with double
// banking the other may still wait for the host's IN token. Unconfigured:
// nothing can leave, nothing to wait for.
bool usb_all_sent() {
  if (!USBDevice.configured()) return true;
  return (UOTGHS->UOTGHS_DEVEPTISR[CDC_TX & 0xF] & UOTGHS_DEVEPTISR_NBUSYBK_Msk) == 0;
}

// The core's UART ring is empty and the last stop bit has left the pin.
bool uart_all_sent() {
  return Serial.availableForWrite() == kUartRingBytes - 1 && (UART->UART_SR & UART_SR_TXEMPTY) != 0;
}

uint32_t trng_word() {
  pmc_enable_periph_clk(ID_TRNG);
  TRNG->TRNG_CR = TRNG_CR_KEY(0x524E47) | TRNG_CR_ENABLE;  // key "RNG"
  // A word is ready after 84 clock cycles; bound the wait anyway.
  const uint32_t t0 = dwt_cycles();
  while ((TRNG->TRNG_ISR & TRNG_ISR_DATRDY) == 0) {
    if (dwt_cycles() - t0 > 1000u * kCyclesPerUs) return dwt_cycles();
  }
  const uint32_t v = TRNG->TRNG_ODATA;
  TRNG->TRNG_CR = TRNG_CR_KEY(0x524E47);  // disable again
  return v;
}

}  // namespace

DueBoard::DueBoard()
    : twi_(twi_port_),
      fw_(0),
      tx_head_(0),
      tx_tail_(0),
      port_(kPortUsb),
      boot_id_(0),
      last_tick_us_(0),
      next_code_(0),
      zero_code_(0),
      tick_ran_(false),
      reset_requested_(false),
      reset_request_cycles_(0),
      clock_last_cycles_(0),
      clock_rem_cycles_(0),
      clock_us_(0) {}

void DueBoard::begin_early() {
  pinMode(kAmpEnablePin, OUTPUT);
  digitalWrite(kAmpEnablePin, LOW);
  pinMode(kSensorDrdyPin, INPUT);
  dwt_start();
  clock_last_cycles_ = dwt_cycles();
  boot_id_ = trng_word();
}

void DueBoard::start(Firmware& fw) {
  fw_ = &fw;
  g_board = this;
  // Right after Firmware::begin() the next code is the 0 V code.
  zero_code_ = fw.next_dac_code();
  next_code_ = zero_code_;
  // analogWrite() does the full DACC setup (clock, mode, channel enable) the
  // first time; the first code the DAC ever drives is the firmware's 0 V code.
  // After this the tick writes DACC_CDR directly (no busy-wait on EOC, and no
  // read-modify-write of DACC_MR racing with loop()).
  analogWriteResolution(12);
  analogWrite(DAC0, next_code_);

  Serial.begin(kUartBaud);
  SerialUSB.begin(0);  // the native port ignores the baud rate
  NVIC_SetPriority(UART_IRQn, kPrioUart);
  NVIC_SetPriority(UOTGHS_IRQn, kPrioUsb);
  twi_.begin();
  start_loopback_adc();

  pmc_enable_periph_clk(kTickId);
  TcChannel& ch = kTickTc->TC_CHANNEL[kTickChannel];
  ch.TC_CCR = TC_CCR_CLKDIS;
  ch.TC_IDR = 0xFFFFFFFFu;
  (void)ch.TC_SR;
  ch.TC_CMR = TC_CMR_TCCLKS_TIMER_CLOCK1 | TC_CMR_WAVE | TC_CMR_WAVSEL_UP_RC;
  ch.TC_RC = kTickRc;
  ch.TC_IER = TC_IER_CPCS;
  NVIC_ClearPendingIRQ(kTickIrq);
  NVIC_SetPriority(kTickIrq, kPrioTick);
  NVIC_EnableIRQ(kTickIrq);
  ch.TC_CCR = TC_CCR_CLKEN | TC_CCR_SWTRG;
}

void DueBoard::on_tick_isr() {
  // The edge: the code computed by the previous tick goes out first, so the
  // DAC update jitter is only the interrupt latency, not the tick's work.
  DACC->DACC_CDR = next_code_;
  const uint32_t c0 = dwt_cycles();
  // Reading the status clears CPCS; without it the ISR re-enters forever.
  (void)kTickTc->TC_CHANNEL[kTickChannel].TC_SR;
  fw_->tick();
  next_code_ = fw_->next_dac_code();
  tick_ran_ = true;
  last_tick_us_ = (dwt_cycles() - c0) / kCyclesPerUs;
}

void DueBoard::start_loopback_adc() {
  // The core's init() has clocked and reset the ADC (12-bit, software trigger,
  // every channel off; variant.cpp, §C10). Free-run mode converts the enabled
  // channel over and over without a trigger, so the tick only reads the
  // channel's data register: it never starts or waits for a conversion (the
  // core's analogRead() busy-waits for DRDY and must not be used here).
  ADC->ADC_CHER = 1u << kLoopbackAdcChannel;
  ADC->ADC_MR |= ADC_MR_FREERUN_ON;
  ADC->ADC_CR = ADC_CR_START;
}

uint16_t DueBoard::loopback_code() {
  return static_cast<uint16_t>(ADC->ADC_CDR[kLoopbackAdcChannel] & ADC_CDR_DATA_Msk);
}

uint64_t DueBoard::now_us() {
  // Called from both the tick ISR and loop(): the extension of the 32-bit
  // counter must not be torn, so it runs with interrupts masked (~20 cycles).
  const uint32_t primask = __get_PRIMASK();
  __disable_irq();
  const uint32_t c = dwt_cycles();
  // Valid while calls are < 51 s apart; the tick calls this every 1 ms.
  const uint32_t delta = (c - clock_last_cycles_) + clock_rem_cycles_;
  clock_last_cycles_ = c;
  clock_us_ += delta / kCyclesPerUs;
  clock_rem_cycles_ = delta % kCyclesPerUs;
  const uint64_t t = clock_us_;
  if (primask == 0) __enable_irq();
  return t;
}

uint32_t DueBoard::tx_space() { return kTxRing - 1u - ((tx_head_ - tx_tail_) % kTxRing); }

uint32_t DueBoard::tx_write(const uint8_t* data, uint32_t len) {
  const uint32_t room = tx_space();
  if (len > room) len = room;
  for (uint32_t i = 0; i < len; ++i) {
    tx_ring_[tx_head_] = data[i];
    tx_head_ = (tx_head_ + 1u) % kTxRing;
  }
  return len;
}

uint32_t DueBoard::link_bytes_per_s() { return port_ == kPortUart ? kUartBytesPerS : kUsbBytesPerS; }

void DueBoard::set_amp_enable(bool on) {
  // Direct PIO set/clear: safe and cheap from the ISR (digitalWrite is neither
  // guaranteed ISR-safe nor cheap).
  const PinDescription& d = g_APinDescription[kAmpEnablePin];
  if (on) {
    d.pPort->PIO_SODR = d.ulPin;
  } else {
    d.pPort->PIO_CODR = d.ulPin;
  }
}

void DueBoard::pull_rx(Firmware& fw) {
  uint32_t n = 0;
  while (n < kRxPerPass) {
    int b = -1;
    if (SerialUSB.available() > 0) {
      // A full RX leaves the bytes in SerialUSB, so the USB peripheral NAKs
      // the host (flow control): a command flood over USB loses nothing.
      if (fw.rx_space() == 0) break;
      b = SerialUSB.read();
      port_ = kPortUsb;
    } else if (Serial.available() > 0) {
      b = Serial.read();
      port_ = kPortUart;
    }
    if (b < 0) break;
    ++n;
    // The UART has no flow control: a byte that does not fit is lost either
    // way, and counted by the firmware (rx_drops).
    (void)fw.rx_push(static_cast<uint8_t>(b));
    if (b == '\n' || b == '\r') break;
  }
}

void DueBoard::push_tx() {
  if (tx_head_ == tx_tail_) return;
  // Contiguous run from the tail.
  const uint32_t run = (tx_head_ > tx_tail_) ? (tx_head_ - tx_tail_) : (kTxRing - tx_tail_);
  uint32_t n = 0;
  if (port_ == kPortUsb) {
    if (!usb_bank_free()) return;
    n = run < 511u ? run : 511u;  // one bank (EPX_SIZE - 1), never a second wait
    (void)SerialUSB.write(&tx_ring_[tx_tail_], n);  // a closed port drops silently
  } else {
    const int free_bytes = Serial.availableForWrite();
    if (free_bytes <= 0) return;
    n = run < static_cast<uint32_t>(free_bytes) ? run : static_cast<uint32_t>(free_bytes);
    (void)Serial.write(&tx_ring_[tx_tail_], n);
  }
  tx_tail_ = (tx_tail_ + n) % kTxRing;
}

void DueBoard::perform_reset_if_due() {
  if (!reset_requested_) return;
  if (reset_request_cycles_ == 0) reset_request_cycles_ = dwt_cycles() | 1u;
  // The reply must have left the chip, not only our ring (reset_gate.h).
  TxDrainState s;
  s.ring_empty = tx_head_ == tx_tail_;
  s.uart_sent = uart_all_sent();
  s.usb_sent = usb_all_sent();
  const uint32_t waited_us = (dwt_cycles() - reset_request_cycles_) / kCyclesPerUs;
  if (!reset_may_fire(s, waited_us)) return;
  // Leave the IPMC unpowered before the pins float through the reset.
  NVIC_DisableIRQ(kTickIrq);
  set_amp_enable(false);
  DACC->DACC_CDR = zero_code_;
  NVIC_SystemReset();
}

void DueBoard::loop_once(Firmware& fw) {
  // Kick the watchdog only if the tick ISR ran since the last pass: a dead
  // tick (or a loop() stuck elsewhere) ends in a watchdog reset.
  if (tick_ran_) {
    tick_ran_ = false;
    watchdogReset();
  }
  pull_rx(fw);
  fw.service();
  push_tx();
  perform_reset_if_due();
}

}  // namespace due
}  // namespace meeso

extern "C" void TC3_Handler() {
  if (meeso::due::g_board != 0) meeso::due::g_board->on_tick_isr();
}
