// The Due board layer's rules, run natively. The pieces that decide (when a
// requested reset may fire, the I2C bus clear and when it runs, the tick's RC
// value, the watchdog mode word) are portable headers in src/due that the
// sketch uses as they are; here they run against models of what the Arduino
// SAM core and the hardware do:
//   - bytes handed to the serial driver leave later, at the link's rate, and
//     an MCU reset loses what the driver still holds (NativeBoard's driver stage);
//   - a target cut off in the middle of a read keeps SDA low until it sees
//     more SCL clocks, across a reset of the master (I2cEmulBus::hold_sda_low);
//   - the TC in WAVSEL "up to RC" counts 0..RC (a period of RC + 1 counts);
//   - the watchdog counts down at 256 Hz and stops in debug state only when
//     WDDBGHLT is set.
// Sources: SAM3X/A datasheet (TC waveform mode, WDT_MR), the I2C-bus
// specification UM10204 section 3.1.16 (bus clear), the Arduino SAM core
// (UART ring of 128 bytes). docs/firmware.md describes the board layer.
#include <gtest/gtest.h>

#include <string>

#include "../src/due/due_pins.h"
#include "../src/due/i2c_bus_clear.h"
#include "../src/due/reset_gate.h"
#include "../src/due/watchdog_mode.h"
#include "firmware.h"
#include "mlx90393_emul.h"
#include "vdue_harness.h"

namespace {

using meeso_test::Harness;

// 115200 baud, 10 bits a byte: 11.52 bytes per ms.
const uint32_t kUartBytesPerTick = 11;

bool has_reply(const Harness& h, const std::string& r) {
  for (const auto& line : h.replies) {
    if (line == r) return true;
  }
  return false;
}

// --- reset: the reply leaves the chip before the MCU resets ----------------

TEST(DueResetGate, FiresOnlyWhenRingUartAndUsbAreEmptyOrAfterTheCap) {
  const meeso::due::TxDrainState all = {true, true, true};
  const meeso::due::TxDrainState ring = {false, true, true};
  const meeso::due::TxDrainState uart = {true, false, true};
  const meeso::due::TxDrainState usb = {true, true, false};
  EXPECT_TRUE(meeso::due::reset_may_fire(all, 0));
  EXPECT_FALSE(meeso::due::reset_may_fire(ring, 0));
  EXPECT_FALSE(meeso::due::reset_may_fire(uart, 0));
  EXPECT_FALSE(meeso::due::reset_may_fire(usb, 0));
  EXPECT_FALSE(meeso::due::reset_may_fire(uart, 19999));
  // The cap: 20 ms.
  EXPECT_TRUE(meeso::due::reset_may_fire(uart, 20000));
  EXPECT_TRUE(meeso::due::reset_may_fire(usb, 20000));
}

TEST(DueResetGate, ResetReplyReachesTheHostOnTheUart) {
  Harness h;
  h.due.board().set_link(kUartBytesPerTick, true);
  h.step(20);
  const uint32_t boots_before = h.due.resets();
  h.send("reset");
  for (int i = 0; i < 60 && h.due.resets() == boots_before; ++i) h.step();
  ASSERT_EQ(boots_before + 1, h.due.resets()) << "the reset never fired";
  h.step(5);
  // The reply sat in the serial driver when the board ring emptied; a reset
  // at that moment would have thrown it away.
  EXPECT_TRUE(has_reply(h, "ok reset"));
  ASSERT_FALSE(h.events.empty());
  EXPECT_EQ(0u, h.events.back().find("! boot "));
}

TEST(DueResetGate, ResetFiresAfter20msWhenTheHostStopsReading) {
  Harness h;
  h.step(20);
  h.due.board().set_link(kUartBytesPerTick, false);  // port open, nobody reading
  h.send("reset");
  h.due.service();  // the command runs; its reply is stuck in the driver
  ASSERT_EQ(0u, h.due.resets());
  uint32_t ticks = 0;
  while (h.due.resets() == 0 && ticks < 200) {
    h.due.step();
    ++ticks;
  }
  // Not before the cap (the reply could still leave), not much after it.
  EXPECT_GE(ticks, 20u);
  EXPECT_LE(ticks, 21u);
}

// --- I2C bus clear ----------------------------------------------------------

TEST(DueBusClear, ReleasesATargetHoldingSdaForAnyBitOfItsByte) {
  for (uint8_t held = 1; held <= meeso::due::kBusClearMaxPulses; ++held) {
    meeso::I2cEmulBus bus;
    meeso::Mlx90393Emul chip;
    bus.attach(meeso::Mlx90393Emul::kDefaultAddress, &chip);
    bus.hold_sda_low(held);
    const uint8_t nop = 0x00;
    uint8_t st = 0;
    ASSERT_EQ(meeso::I2cStatus::kTimeout, bus.transfer(0x0C, &nop, 1, &st, 1));
    const meeso::due::BusClearResult r = meeso::due::i2c_bus_clear(bus);
    EXPECT_EQ(held, r.pulses) << "held " << int(held);
    EXPECT_TRUE(r.sda_free);
    EXPECT_EQ(1u, bus.stops()) << "a STOP ends the clear";
    EXPECT_TRUE(bus.lines_released());
    EXPECT_EQ(meeso::I2cStatus::kOk, bus.transfer(0x0C, &nop, 1, &st, 1));
  }
}

TEST(DueBusClear, AFreeBusGetsNoPulsesOnlyTheStop) {
  meeso::I2cEmulBus bus;
  const meeso::due::BusClearResult r = meeso::due::i2c_bus_clear(bus);
  EXPECT_EQ(0u, r.pulses);
  EXPECT_EQ(1u, bus.scl_pulses()) << "one SCL rise: the STOP's";
  EXPECT_TRUE(r.sda_free);
  EXPECT_EQ(1u, bus.stops());
}

TEST(DueBusClear, AShortedLineStopsAfterNinePulsesAndReportsIt) {
  meeso::I2cEmulBus bus;
  bus.set_stuck(true);
  const meeso::due::BusClearResult r = meeso::due::i2c_bus_clear(bus);
  EXPECT_EQ(9u, r.pulses);
  EXPECT_FALSE(r.sda_free);
}

uint32_t sensor_faults(const Harness& h) { return h.due.fw().faults_active() & meeso::kSensorFaultMask; }

TEST(DueBusClear, AChipHoldingSdaAcrossAResetIsClearedBeforeTheFirstTransfer) {
  Harness h;
  h.step(100);
  ASSERT_TRUE(h.due.fw().driver().streaming());
  // The MCU resets while the chip is sending a byte of an RM answer: it goes
  // on holding SDA low (its power never dropped).
  h.due.bus().hold_sda_low(6);
  h.due.reset();
  const uint32_t timeouts_before = h.due.bus().timeouts();
  for (int i = 0; i < 100; ++i) {
    h.step();
    ASSERT_EQ(0u, sensor_faults(h)) << "tick " << i;
  }
  EXPECT_EQ(timeouts_before, h.due.bus().timeouts()) << "no transaction ever met the held bus";
  EXPECT_EQ(0u, h.due.bus().sda_hold_clocks());
  EXPECT_TRUE(h.due.fw().driver().streaming());
}

TEST(DueBusClear, AStuckBusWhileStreamingIsClearedAndTheSensorComesBack) {
  Harness h;
  h.step(100);
  ASSERT_TRUE(h.due.fw().driver().streaming());
  const uint32_t samples_before = h.due.fw().samples();
  const uint32_t recoveries_before = h.due.board().master().recoveries();
  h.due.bus().hold_sda_low(3);  // e.g. a glitch in the middle of a read
  h.step(5);
  EXPECT_NE(0u, h.due.fw().faults_latched() & meeso::kFaultSensorTimeout);
  EXPECT_EQ(recoveries_before + 1, h.due.board().master().recoveries());
  // The driver retries after its back-off (50 ms) and streams again.
  h.step(200);
  EXPECT_EQ(0u, sensor_faults(h));
  EXPECT_TRUE(h.due.fw().driver().streaming());
  EXPECT_GT(h.due.fw().samples(), samples_before + 20);
}

// --- the 1 ms tick ----------------------------------------------------------

// The TC counter in waveform mode, WAVSEL = UP_RC: it counts up each clock
// and, on the clock after it matched RC, restarts from 0. Returns the clocks
// between two RC compares (CPCS).
uint32_t up_rc_period_clocks(uint32_t rc) {
  uint32_t cv = 0;
  uint32_t clocks = 0;
  int compares = 0;
  uint32_t first = 0;
  for (;;) {
    // one clock
    cv = (cv == rc) ? 0 : cv + 1;
    ++clocks;
    if (cv == rc) {
      if (compares++ == 1) return clocks - first;
      first = clocks;
    }
  }
}

TEST(DueTick, RcGivesExactlyOneMillisecond) {
  EXPECT_EQ(5u, up_rc_period_clocks(4)) << "the model: RC + 1 clocks";
  const uint64_t period = up_rc_period_clocks(meeso::due::kTickRc);
  // TIMER_CLOCK1 = MCK / 2 = 42 MHz.
  EXPECT_EQ(42000000u, meeso::due::kTickClockHz);
  EXPECT_EQ(static_cast<uint64_t>(meeso::kTickUs) * 1000u,
            period * 1000000000ull / meeso::due::kTickClockHz);
  EXPECT_EQ(0u, (period * 1000000000ull) % meeso::due::kTickClockHz);
}

// --- watchdog ---------------------------------------------------------------

// The SAM3X watchdog as its mode word configures it: a 12-bit down counter at
// 256 Hz, reloaded with WDV on restart; reaching 0 with WDRSTEN resets.
class WdtModel {
 public:
  explicit WdtModel(uint32_t mode) : mode_(mode), counter_(mode & meeso::due::kWdtMrWdvMask), fired_(false) {}
  void restart() { counter_ = mode_ & meeso::due::kWdtMrWdvMask; }
  // Advances by one watchdog clock (1/256 s).
  void clock(bool debug_halted) {
    if (debug_halted && (mode_ & meeso::due::kWdtMrWddbghlt)) return;
    if (counter_ > 0) --counter_;
    if (counter_ == 0 && (mode_ & meeso::due::kWdtMrWdrsten)) fired_ = true;
  }
  bool fired() const { return fired_; }

 private:
  uint32_t mode_;
  uint32_t counter_;
  bool fired_;
};

TEST(DueWatchdog, ModeWordIs250msWithResetAndDebugHalt) {
  const uint32_t mode = meeso::due::wdt_mode_word(meeso::due::kWatchdogMs);
  EXPECT_EQ(64u, mode & 0xFFFu) << "WDV = 250 ms x 256 Hz";
  EXPECT_EQ(64u, (mode >> 16) & 0xFFFu) << "WDD = WDV: no window";
  EXPECT_NE(0u, mode & (1u << 13)) << "WDRSTEN";
  EXPECT_NE(0u, mode & (1u << 28)) << "WDDBGHLT";
  EXPECT_EQ(0u, mode & (1u << 29)) << "WDIDLEHLT off: idle still counts";
  EXPECT_EQ(0u, mode & (1u << 15)) << "WDDIS off";
}

TEST(DueWatchdog, ADebuggerHaltDoesNotResetTheBoard) {
  WdtModel wdt(meeso::due::wdt_mode_word(meeso::due::kWatchdogMs));
  for (int i = 0; i < 256 * 60; ++i) wdt.clock(true);  // a minute at a breakpoint
  EXPECT_FALSE(wdt.fired());
}

TEST(DueWatchdog, AHungLoopStillResetsTheBoard) {
  WdtModel wdt(meeso::due::wdt_mode_word(meeso::due::kWatchdogMs));
  for (int i = 0; i < 256 * 10; ++i) {  // 10 s, kicked every 100 ms
    wdt.clock(false);
    if (i % 25 == 0) wdt.restart();
  }
  EXPECT_FALSE(wdt.fired());
  for (int i = 0; i < 66; ++i) wdt.clock(false);  // 258 ms without a kick
  EXPECT_TRUE(wdt.fired());
}

}  // namespace
