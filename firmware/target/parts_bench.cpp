#include "parts_bench.h"

#include <stdint.h>

#include <new>

#include "config.h"
#include "field_calibration.h"
#include "firmware_types.h"
#include "instr_counter.h"
#include "mlx90393_driver.h"
#include "output_stage.h"
#include "phase_tracker.h"
#include "runner_io.h"
#include "scenario_board.h"
#include "supervisor.h"
#include "telemetry.h"
#include "voltage_laws.h"

namespace parts_bench {

namespace {

enum Part { kDriver, kAngle, kOnSample, kOnTick, kPredict, kSupervisor, kLaw, kOutput, kTelemetry,
            kParts };
const char* const kNames[kParts] = {"driver_step(excl. emulator)", "field_angle_rad",
                                    "tracker.on_sample",           "tracker.on_tick",
                                    "tracker.predict_rad",         "supervisor.step",
                                    "laws.evaluate",               "output.code_for",
                                    "telemetry.push"};

struct Acc {
  uint32_t max;
  uint64_t sum;
  uint32_t n;
};
Acc g_acc[kParts];

void add(Part p, uint32_t units, uint32_t excluded_units, uint32_t bus_calls) {
  uint32_t v = instr::to_instructions(units - excluded_units);
  const uint32_t overhead = instr::bracket_instructions() * (bus_calls + 1u);
  v = v > overhead ? v - overhead : 0u;
  Acc& a = g_acc[p];
  if (v > a.max) a.max = v;
  a.sum += v;
  ++a.n;
}

alignas(8) uint8_t g_board_mem[sizeof(scenario::ScenarioBoard)];

void stretch(meeso::Mode mode, uint32_t ticks) {
  scenario::ScenarioBoard* board = new (g_board_mem) scenario::ScenarioBoard(99);
  board->field().reset(99, 1.0f, 8.0f);
  meeso::Config cfg = meeso::config_defaults();
  cfg.mode = mode;
  cfg.cal.offset_x_ut = scenario::kCentreXUt;
  cfg.cal.offset_y_ut = scenario::kCentreYUt;
  cfg.cal.w_xx = 0.00125f;
  cfg.cal.w_xy = 0.000375f;
  cfg.cal.w_yx = 0.0f;
  cfg.cal.w_yy = -0.0025f;
  cfg.tele.decimation = 1;
  static meeso::Mlx90393Driver driver;
  static meeso::PhaseTracker tracker;
  static meeso::VoltageLaws laws;
  static meeso::OutputStage output;
  static meeso::Supervisor supervisor;
  static meeso::TelemetryQueue telemetry;
  new (&driver) meeso::Mlx90393Driver();
  tracker.reset();
  laws.reset();
  new (&output) meeso::OutputStage();
  supervisor.reset();
  telemetry.reset();
  driver.configure(cfg.sensor, cfg.sup.stale_limit_ms);
  output.configure(cfg.out);
  meeso::FieldSample last;
  last.bx_ut = 0.0f;
  last.by_ut = 0.0f;
  // Measured only once locked: the budget is about the steady state.
  for (uint32_t t = 0; t < ticks; ++t) {
    board->advance_tick();
    const uint64_t now = board->now_us();
    const bool measure = tracker.lock() == meeso::LockState::kLocked;
    meeso::FieldSample s;
    const uint32_t ex0 = board->metered().excluded_units();
    const uint32_t c0 = board->metered().calls();
    uint32_t u0 = instr::now();
    const bool fresh = driver.step(board->sensor_bus(), now, &s);
    uint32_t u1 = instr::now();
    if (measure) add(kDriver, u1 - u0, board->metered().excluded_units() - ex0, board->metered().calls() - c0);
    if (fresh) {
      last = s;
      u0 = instr::now();
      const float th = meeso::field_angle_rad(cfg.cal, s.bx_ut, s.by_ut);
      u1 = instr::now();
      tracker.on_sample(th, s.t_us);
      const uint32_t u2 = instr::now();
      if (measure) {
        add(kAngle, u1 - u0, 0, 0);
        add(kOnSample, u2 - u1, 0, 0);
      }
    }
    u0 = instr::now();
    tracker.on_tick(now);
    u1 = instr::now();
    const float theta = tracker.predict_rad(now + 1000u);
    const uint32_t u2 = instr::now();
    const bool energise = supervisor.step(cfg, driver.faults(), now, now, false);
    const uint32_t u3 = instr::now();
    meeso::LawInputs in;
    in.theta_rad = theta;
    in.locked = tracker.lock() == meeso::LockState::kLocked;
    in.have_sample = true;
    in.axis_field_ut = cfg.law.delay_axis ? last.by_ut : last.bx_ut;
    // The rest of the inputs as Firmware::evaluate_law_ fills them (DELAY uses them).
    in.sample_fresh = fresh;
    const uint32_t t_sample = static_cast<uint32_t>(last.t_us);
    in.sample_t_us = cfg.law.delay_axis ? t_sample + driver.half_axis_us() : t_sample - driver.half_axis_us();
    in.now_us = static_cast<uint32_t>(now);
    in.sample_xy_us = driver.xy_time_us();
    float volts = laws.evaluate(cfg, in);
    const uint32_t u4 = instr::now();
    if (!energise) volts = 0.0f;
    float applied = 0.0f;
    const uint16_t code = output.code_for(volts, &applied);
    const uint32_t u5 = instr::now();
    meeso::TickSnapshot snap;
    snap.seq = 0;
    snap.tick = t;
    snap.bx_ut = last.bx_ut;
    snap.by_ut = last.by_ut;
    snap.theta_rad = theta;
    snap.freq_hz = tracker.freq_hz();
    snap.lock = static_cast<uint8_t>(tracker.lock());
    snap.mode = static_cast<uint8_t>(cfg.mode);
    snap.v_cmd_v = applied;
    snap.dac_code = code;
    snap.faults = supervisor.active();
    snap.tick_us = 0;
    telemetry.push(snap);
    const uint32_t u6 = instr::now();
    meeso::TickSnapshot drained;
    while (telemetry.pop(&drained)) {
    }
    if (measure) {
      add(kOnTick, u1 - u0, 0, 0);
      add(kPredict, u2 - u1, 0, 0);
      add(kSupervisor, u3 - u2, 0, 0);
      add(kLaw, u4 - u3, 0, 0);
      add(kOutput, u5 - u4, 0, 0);
      add(kTelemetry, u6 - u5, 0, 0);
    }
  }
  board->~ScenarioBoard();
}

// What one soft-float operation costs here (libgcc's Cortex-M3 routines plus
// the call): volatile operands so every iteration really calls the routine.
volatile float g_fa = 1.2345f;
volatile float g_fb = -0.6789f;
volatile float g_fr = 0.0f;
volatile int32_t g_ir = 0;

void float_op_costs() {
  const uint32_t kN = 64;
  uint32_t units[6];
  uint32_t t0 = instr::now();
  for (uint32_t i = 0; i < kN; ++i) g_fr = g_fa;  // loop + volatile traffic only
  units[0] = instr::now() - t0;
  t0 = instr::now();
  for (uint32_t i = 0; i < kN; ++i) g_fr = g_fa + g_fb;
  units[1] = instr::now() - t0;
  t0 = instr::now();
  for (uint32_t i = 0; i < kN; ++i) g_fr = g_fa * g_fb;
  units[2] = instr::now() - t0;
  t0 = instr::now();
  for (uint32_t i = 0; i < kN; ++i) g_fr = g_fa / g_fb;
  units[3] = instr::now() - t0;
  t0 = instr::now();
  for (uint32_t i = 0; i < kN; ++i) g_ir = static_cast<int32_t>(g_fa * 1000.0f);
  units[4] = instr::now() - t0;
  t0 = instr::now();
  for (uint32_t i = 0; i < kN; ++i) g_fr = (g_fa < g_fb) ? g_fa : g_fb;
  units[5] = instr::now() - t0;
  const uint32_t base = instr::to_instructions(units[0]);
  const char* const names[6] = {"", "add", "mul", "div", "mul+f2i", "compare"};
  runner_io::Line l;
  l.s("soft_float instructions per op (loop overhead removed):");
  for (int k = 1; k < 6; ++k) {
    const uint32_t v = instr::to_instructions(units[k]);
    l.s(" ").s(names[k]).s("=").u(v > base ? (v - base + kN / 2) / kN : 0u);
  }
  runner_io::print(l.c_str());
}

// Configuration adoption happens inside tick() (the mailbox): the setters
// that run there must be cheap too.
void adoption_costs() {
  static meeso::Mlx90393Driver driver;
  static meeso::OutputStage output;
  meeso::Config cfg = meeso::config_defaults();
  new (&driver) meeso::Mlx90393Driver();
  driver.configure(cfg.sensor, cfg.sup.stale_limit_ms);
  cfg.sensor.osr = 1;
  // service() plans the sensor and builds the output stage; the tick only
  // applies the plan and copies the stage. Both halves are reported.
  meeso::Mlx90393Driver::Plan plan;
  uint32_t t0 = instr::now();
  meeso::Mlx90393Driver::plan(cfg.sensor, &plan);
  const uint32_t drv_plan = instr::to_instructions(instr::now() - t0);
  t0 = instr::now();
  driver.apply(plan, cfg.sup.stale_limit_ms);
  const uint32_t drv_apply = instr::to_instructions(instr::now() - t0);
  new (&output) meeso::OutputStage();
  cfg.out.cal_volts_a = -3.2f;
  t0 = instr::now();
  output.configure(cfg.out);
  const uint32_t out = instr::to_instructions(instr::now() - t0);
  static meeso::OutputStage copy;
  t0 = instr::now();
  copy = output;
  const uint32_t out_copy = instr::to_instructions(instr::now() - t0);
  runner_io::Line l;
  l.s("adoption: in tick driver.apply(osr change)=").u(drv_apply).s(" output copy=").u(out_copy);
  l.s(" | in service driver.plan=").u(drv_plan).s(" output.configure=").u(out);
  runner_io::print(l.c_str());
}

}  // namespace

void run() {
  if (instr::units_per_kinstr() == 0) return;
  float_op_costs();
  adoption_costs();
  for (int p = 0; p < kParts; ++p) g_acc[p] = Acc();
  stretch(meeso::Mode::kSquare, 3000);
  stretch(meeso::Mode::kSine, 3000);
  stretch(meeso::Mode::kDelay, 3000);
  for (int p = 0; p < kParts; ++p) {
    const Acc& a = g_acc[p];
    runner_io::Line l;
    l.s("part ").s(kNames[p]).s(" max=").u(a.max).s(" mean=").u(a.n ? static_cast<uint32_t>(a.sum / a.n) : 0u);
    l.s(" calls=").u(a.n);
    runner_io::print(l.c_str());
  }
}

}  // namespace parts_bench
