// Pin and timing choices of the Due build (docs/firmware.md has the wiring).
#ifndef MEESO_DUE_PINS_H
#define MEESO_DUE_PINS_H

#include <stdint.h>

namespace meeso {
namespace due {

// Amplifier-enable output (relay / analog switch in series with the IPMC).
// Active high. SAM3X pins come out of reset as inputs with their pull-ups on,
// so the driver stage needs an external pull-down (10 kOhm) to stay off while
// the MCU is in reset, erased or in SAM-BA.
static const uint32_t kAmpEnablePin = 22;
// Optional MLX90393 INT/DRDY input, wired but not used by the polled driver.
static const uint32_t kSensorDrdyPin = 23;
// The output read-back divider (docs/firmware.md, output self-test) on A0,
// which is PA16 = ADC channel AD7 (variants/arduino_due_x/variant.cpp).
static const uint32_t kLoopbackAdcChannel = 7;

// Tick: TC1 block channel 0 (= TC3, unused by the core) at TIMER_CLOCK1 =
// MCK/2 = 42 MHz. In WAVSEL "up to RC" the counter runs 0, 1, ..., RC and the
// RC compare resets it on the next clock, so a period is RC + 1 counts (SAM3X
// datasheet, TC chapter, waveform mode): RC = 41999 gives exactly 42000 counts
// = 1 ms. RC = 42000 would make every tick 1/42000 (24 ppm) too long.
static const uint32_t kTickClockHz = 42000000u;
static const uint32_t kTickRc = 41999;
// Watchdog period: loop() must see at least one fresh tick this often. The
// WDT counts at 256 Hz, so the period has a 3.9 ms granularity.
static const uint32_t kWatchdogMs = 250;
// The programming port's UART rate.
static const uint32_t kUartBaud = 115200;

}  // namespace due
}  // namespace meeso

#endif  // MEESO_DUE_PINS_H
