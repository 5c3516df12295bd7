// libFuzzer target: arbitrary host bytes into a virtual Due running with a
// turning field, interleaved with ticks and sensor faults chosen by the input.
// Invariants after every tick (abort on violation, so libFuzzer reports it):
//   - the DAC takes the code computed in the previous tick;
//   - that code's volts, under the calibration it was computed with, and the
//     commanded volts are within +-3 V;
//   - every device line carries a correct *crc and ends in \r\n, and is printable
//     ASCII before that (host bytes echoed in errors are escaped).
// Sanitizers (ASan, UBSan) catch memory and arithmetic faults on the way.
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <new>

#include "crc16.h"
#include "meeso_native.h"
#include "text_format.h"
#include "virtual_due.h"

namespace {

alignas(meeso::VirtualDue) unsigned char g_storage[sizeof(meeso::VirtualDue)];

// The device output, split into lines and checked.
// With `echo on` (term.echo, for a person at a terminal) the device also sends back
// what was typed, between and inside its lines; from then on in a run (echo may go
// off again mid-line, or with a reset) the lines are not checked, the DAC still is.
struct LineCheck {
  char line[512];
  size_t len = 0;
  bool echo_seen = false;
  void feed(const uint8_t* p, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      if (len >= sizeof line) {
        if (!echo_seen) abort();  // a device line without an end
        len = 0;
      }
      line[len++] = static_cast<char>(p[i]);
      if (p[i] == '\n') {
        if (!echo_seen) check();
        len = 0;
      }
    }
  }
  void check() const {
    if (len < 8 || line[len - 2] != '\r' || line[len - 7] != '*') abort();
    uint16_t crc;
    if (!meeso::parse_hex16(line + len - 6, 4, &crc)) abort();
    if (crc != meeso::crc16_ccitt(line, len - 7)) abort();
    for (size_t i = 0; i + 2 < len; ++i) {
      const uint8_t b = static_cast<uint8_t>(line[i]);
      if (b < 0x20 || b > 0x7E) abort();  // a raw control byte would reach a person's terminal
    }
  }
};

void check_tick(meeso::VirtualDue& due, uint16_t expected_dac, bool was_reset) {
  if (was_reset) {
    // A reset (the `reset` command) puts the boot code, 0 V, on the DAC.
    const float v0 = due.fw().v_out_for(due.dac_code());
    if (!(v0 > -0.01f && v0 < 0.01f)) abort();
  } else if (due.dac_code() != expected_dac) {
    abort();
  }
  const meeso::Firmware& fw = due.fw();
  const uint16_t next = fw.next_dac_code();
  if (next > 4095) abort();
  const float v = fw.v_out_for(next);
  if (!(v >= -3.0f && v <= 3.0f)) abort();
  const float vc = fw.v_cmd_v();
  if (!(vc >= -3.0f && vc <= 3.0f)) abort();
}

void tick(meeso::VirtualDue& due, LineCheck& lc, double* theta, double rate) {
  *theta += rate;
  due.set_field_ut(static_cast<float>(150.0 + 1800.0 * cos(*theta)), static_cast<float>(-80.0 - 900.0 * sin(*theta)),
                   0.0f);
  const uint16_t expected = due.fw().next_dac_code();
  const uint32_t resets = due.resets();
  due.step();
  check_tick(due, expected, due.resets() != resets);
  uint8_t buf[1024];
  size_t n;
  if (due.fw().echo_on()) lc.echo_seen = true;
  while ((n = due.tx_read(buf, sizeof buf)) > 0) lc.feed(buf, n);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  meeso::VirtualDue* due = new (g_storage) meeso::VirtualDue(1);
  LineCheck lc;
  double theta = 0.0;
  // The first byte picks the magnet speed (0 .. ~5 Hz, either sense).
  const double rate = size > 0 ? (static_cast<int>(data[0]) - 128) * 2.0 * M_PI * 5.0 / 128.0 / 1000.0 : 0.006;
  for (int i = 0; i < 20; ++i) tick(*due, lc, &theta, rate);
  for (size_t i = 1; i < size; ++i) {
    const uint8_t b = data[i];
    // Bytes 0x01..0x06 after a 0x00 inject/clear a sensor fault; 0x00 0x00 resets.
    if (b == 0x00 && i + 1 < size) {
      const uint8_t f = data[++i];
      if (f == 0) {
        due->reset();
      } else {
        meeso::apply_native_fault(due->bus(), due->sensor(), f & 0x7, (f & 0x80) != 0);
      }
      continue;
    }
    due->fw().rx_push(b);
    if (b == '\n' || b == '\r') {
      const int ticks = 1 + (i % 3);
      for (int t = 0; t < ticks; ++t) tick(*due, lc, &theta, rate);
    }
  }
  // A tail long enough for the last command's effect on the DAC, a telemetry
  // frame at >= 25 Hz and a reset's 20 ms drain cap; longer tails only cost
  // inputs per second (the tail was most of an input's ticks).
  for (int i = 0; i < 50; ++i) tick(*due, lc, &theta, rate);
  due->~VirtualDue();
  return 0;
}
