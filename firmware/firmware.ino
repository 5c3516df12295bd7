// meeso firmware for the Arduino Due: reads the MLX90393 over I2C at 1 kHz,
// tracks the rotating magnet's angle and drives the IPMC through DAC0 and the
// amplifier stage. Everything that matters lives in src/core (portable, also
// built natively and for QEMU); this sketch only wires it to the Due board
// layer in src/due. Architecture, timing, safety and wiring: docs/firmware.md.
#include "src/core/firmware.h"
#include "src/due/due_board.h"
#include "src/due/due_pins.h"

static meeso::due::DueBoard g_board;
static meeso::Firmware g_firmware(g_board);

// main() calls this before init(); the SAM3X watchdog mode register can be
// written once per reset, so this is the only place it can be enabled
// (docs/reference/due.md §5). loop() kicks it only while the tick ISR is alive.
void watchdogSetup() { watchdogEnable(meeso::due::kWatchdogMs); }

void setup() {
  g_board.begin_early();       // amplifier off before anything else
  g_firmware.begin();          // OFF mode, 0 V code, boot banner queued
  g_board.start(g_firmware);   // DAC at the 0 V code, serial ports, I2C, 1 kHz tick
}

void loop() { g_board.loop_once(g_firmware); }
