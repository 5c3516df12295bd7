// Runs every golden scenario (scenarios.cpp) through the unmodified portable
// firmware and writes, per scenario, the DAC code written at each tick's edge
// with the amplifier-enable line (<name>.dac) and every byte the firmware sent
// to the host (<name>.tx), into the current directory. The same source is
// built natively (g++) and for the Cortex-M3 (QEMU mps2-an385); run.sh
// compares the files. On the Cortex-M3 it also counts instructions per tick
// (instr_counter.h), excluding the emulator's, and prints them.
//
// The loop per tick is the Due's: the edge writes the code computed by the
// previous tick, then tick(), then the background service(), then the link.
#include <stdint.h>

#include <new>

#include "firmware.h"
#include "instr_counter.h"
#include "parts_bench.h"
#include "runner_io.h"
#include "scenario_board.h"
#include "scenarios.h"
#include "stack_probe.h"

namespace {

using runner_io::Line;

// FNV-1a, 32 bit: a one-line fingerprint of each output in the summary.
struct Fnv {
  uint32_t h = 2166136261u;
  void add(const uint8_t* p, uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 16777619u;
    }
  }
};

struct Stats {
  uint32_t max = 0;
  uint32_t max_at = 0;
  uint64_t sum = 0;
  uint32_t n = 0;
  void add(uint32_t v, uint32_t at) {
    if (v > max) {
      max = v;
      max_at = at;
    }
    sum += v;
    ++n;
  }
  uint32_t mean() const { return n == 0 ? 0 : static_cast<uint32_t>((sum + n / 2) / n); }
};

// Static storage, constructed afresh per scenario: no heap anywhere.
alignas(8) uint8_t g_board_mem[sizeof(scenario::ScenarioBoard)];
alignas(8) uint8_t g_fw_mem[sizeof(meeso::Firmware)];

Stats g_tick_all;
Stats g_service_cmd_all;
Stats g_service_idle_all;

// Instructions of a bracketed call, minus the emulator's and the brackets'.
uint32_t net_instructions(uint32_t units, uint32_t excluded_units, uint32_t bus_calls) {
  const uint32_t gross = instr::to_instructions(units - excluded_units);
  // Each metered bus call contributes one extra bracket of its own; the
  // outer bracket one more.
  const uint32_t overhead = instr::bracket_instructions() * (bus_calls + 1u);
  return gross > overhead ? gross - overhead : 0u;
}

void put_dac_line(uint16_t code, bool amp) {
  // "dddd a\n": fixed width, so a diff points at the tick directly.
  char line[7];
  line[0] = static_cast<char>('0' + (code / 1000u) % 10u);
  line[1] = static_cast<char>('0' + (code / 100u) % 10u);
  line[2] = static_cast<char>('0' + (code / 10u) % 10u);
  line[3] = static_cast<char>('0' + code % 10u);
  line[4] = ' ';
  line[5] = amp ? '1' : '0';
  line[6] = '\n';
  runner_io::write(line, sizeof(line));
}

uint32_t g_stack_max = 0;

bool run_one(const scenario::Scenario& sc, bool counting) {
  stack_probe::paint();
  scenario::ScenarioBoard* board = new (g_board_mem) scenario::ScenarioBoard(sc.seed);
  board->field().reset(sc.seed, sc.freq_hz, sc.noise_ut);
  meeso::Firmware* fw = new (g_fw_mem) meeso::Firmware(*board);

  // Semihosting writes one file at a time: the DAC lines stream into the
  // .dac file, the host bytes are kept in RAM and written after the run.
  Line path;
  path.s(sc.name).s(".dac");
  if (!runner_io::open(path.c_str())) return false;

  fw->begin();
  Fnv dac_hash;
  Fnv tx_hash;
  uint32_t tx_total = 0;
  // TX bytes of the whole run, kept for the .tx file (bounded).
  static uint8_t tx_log[96 * 1024];
  uint32_t tx_log_n = 0;
  bool tx_overflow = false;

  // Safety invariants checked on every edge, in both builds: never beyond
  // +-3 V; and with the sensor gone (NAK, stuck bus, unplug) the 0 V code and
  // the amplifier off from the second edge after the fault appeared.
  uint32_t violations = 0;
  uint32_t first_violation_tick = 0;
  bool sensor_gone = false;
  uint32_t gone_deadline = 0;

  static uint8_t seen_codes[4096 / 8];
  for (uint32_t i = 0; i < sizeof(seen_codes); ++i) seen_codes[i] = 0;
  uint32_t distinct = 0;

  Stats tick_stats;
  Stats service_cmd;
  Stats service_idle;
  uint32_t ev = 0;
  for (uint32_t t = 0; t < sc.ticks; ++t) {
    bool command_this_tick = false;
    while (ev < sc.n_events && sc.events[ev].tick == t) {
      const scenario::Event& e = sc.events[ev];
      switch (e.kind) {
        case scenario::EventKind::kCommand: {
          for (const char* p = e.text; *p != '\0'; ++p) fw->rx_push(static_cast<uint8_t>(*p));
          fw->rx_push('\n');
          command_this_tick = true;
          break;
        }
        case scenario::EventKind::kFreq:
          board->field().set_freq(board->clock().now_us(), e.value);
          break;
        case scenario::EventKind::kFaultOn:
          board->fault(e.fault, true);
          if (e.fault == 1 || e.fault == 2 || e.fault == 6) {
            sensor_gone = true;
            gone_deadline = t + 2;
          }
          break;
        case scenario::EventKind::kFaultOff:
          board->fault(e.fault, false);
          if (e.fault == 1 || e.fault == 2 || e.fault == 6) sensor_gone = false;
          break;
      }
      ++ev;
    }

    board->advance_tick();
    // The edge: the DAC shows what the previous tick computed.
    const uint16_t code = fw->next_dac_code();
    const bool amp = board->amp_enabled();
    put_dac_line(code, amp);
    const uint8_t rec[3] = {static_cast<uint8_t>(code & 0xFFu), static_cast<uint8_t>(code >> 8),
                            static_cast<uint8_t>(amp ? 1u : 0u)};
    dac_hash.add(rec, 3);
    if (code < 4096u && (seen_codes[code >> 3] & (1u << (code & 7u))) == 0) {
      seen_codes[code >> 3] = static_cast<uint8_t>(seen_codes[code >> 3] | (1u << (code & 7u)));
      ++distinct;
    }
    const float v_edge = fw->v_out_for(code);
    const bool over = !(v_edge >= -meeso::kHardLimitV && v_edge <= meeso::kHardLimitV);
    const bool live = sensor_gone && t >= gone_deadline && (amp || !(v_edge > -0.005f && v_edge < 0.005f));
    if (over || live) {
      if (violations == 0) first_violation_tick = t;
      ++violations;
    }

    const uint32_t ex0 = board->metered().excluded_units();
    const uint32_t calls0 = board->metered().calls();
    const uint32_t u0 = instr::now();
    fw->tick();
    const uint32_t u1 = instr::now();
    const uint32_t ex1 = board->metered().excluded_units();
    const uint32_t calls1 = board->metered().calls();
    fw->service();
    const uint32_t u2 = instr::now();
    if (counting) {
      const uint32_t tk = net_instructions(u1 - u0, ex1 - ex0, calls1 - calls0);
      tick_stats.add(tk, t);
      g_tick_all.add(tk, t);
      const uint32_t sv = net_instructions(u2 - u1, board->metered().excluded_units() - ex1,
                                           board->metered().calls() - calls1);
      if (command_this_tick) {
        service_cmd.add(sv, t);
        g_service_cmd_all.add(sv, t);
      } else {
        service_idle.add(sv, t);
        g_service_idle_all.add(sv, t);
      }
    }

    const uint8_t* tx = 0;
    const uint32_t n = board->take_tx(&tx);
    tx_hash.add(tx, n);
    tx_total += n;
    for (uint32_t i = 0; i < n; ++i) {
      if (tx_log_n < sizeof(tx_log)) {
        tx_log[tx_log_n++] = tx[i];
      } else {
        tx_overflow = true;
      }
    }
  }
  runner_io::close();

  path = Line();
  path.s(sc.name).s(".tx");
  if (!runner_io::open(path.c_str())) return false;
  runner_io::write(tx_log, tx_log_n);
  runner_io::close();

  Line out;
  out.s("scenario ").s(sc.name).s(" ticks=").u(sc.ticks).s(" dac_fnv=").hex8(dac_hash.h);
  out.s(" tx_fnv=").hex8(tx_hash.h).s(" tx_bytes=").u(tx_total);
  out.s(" samples=").u(fw->samples()).s(" lock=").u(static_cast<uint32_t>(fw->lock()));
  out.s(" latched=").hex8(fw->faults_latched());
  if (tx_overflow) out.s(" TX_LOG_TRUNCATED");
  out.s(" distinct_codes=").u(distinct);
  const bool too_few = distinct < sc.min_distinct_codes;
  if (too_few) out.s(" TOO_FEW_CODES(expected>=").u(sc.min_distinct_codes).s(")");
  if (violations != 0) out.s(" SAFETY_VIOLATIONS=").u(violations).s(" first_at_tick=").u(first_violation_tick);
  runner_io::print(out.c_str());
  if (counting) {
    Line b;
    b.s("bench ").s(sc.name).s(" tick_max=").u(tick_stats.max).s(" at_tick=").u(tick_stats.max_at);
    b.s(" tick_mean=").u(tick_stats.mean()).s(" service_cmd_max=").u(service_cmd.max);
    b.s(" service_cmd_mean=").u(service_cmd.mean()).s(" service_idle_max=").u(service_idle.max);
    b.s(" service_idle_mean=").u(service_idle.mean());
    const uint32_t stack = stack_probe::depth();
    if (stack > g_stack_max) g_stack_max = stack;
    b.s(" stack_bytes=").u(stack);
    runner_io::print(b.c_str());
  }
  fw->~Firmware();
  board->~ScenarioBoard();
  return !tx_overflow && violations == 0 && !too_few;
}

}  // namespace

int main() {
  instr::start();
  const bool counting = instr::calibrate();
  if (counting) {
    Line c;
    c.s("calibration units_per_kinstr=").u(instr::units_per_kinstr());
    c.s(" bracket_instructions=").u(instr::bracket_instructions());
    runner_io::print(c.c_str());
  }
  uint32_t failed = 0;
  for (uint32_t i = 0; i < scenario::count(); ++i) {
    if (!run_one(scenario::get(i), counting)) {
      Line e;
      e.s("scenario ").s(scenario::get(i).name).s(" ERROR: safety invariant violated, too few distinct DAC codes, or an output file / the TX log failed");
      runner_io::print(e.c_str());
      ++failed;
    }
  }
  if (counting) {
    parts_bench::run();
    Line s;
    s.s("bench_total tick_max=").u(g_tick_all.max).s(" tick_mean=").u(g_tick_all.mean());
    s.s(" service_cmd_max=").u(g_service_cmd_all.max).s(" service_cmd_mean=").u(g_service_cmd_all.mean());
    s.s(" service_idle_max=").u(g_service_idle_all.max).s(" stack_bytes_max=").u(g_stack_max);
    runner_io::print(s.c_str());
  }
  Line done;
  done.s("runner done scenarios=").u(scenario::count()).s(" errors=").u(failed);
  runner_io::print(done.c_str());
  return failed == 0 ? 0 : 1;
}
