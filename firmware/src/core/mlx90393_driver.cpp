#include "mlx90393_driver.h"

#include "firmware_types.h"
#include "mlx90393_regs.h"

namespace meeso {

namespace {

const uint8_t kSmXy = static_cast<uint8_t>(mlx::kCmdSm | mlx::kAxisXY);
const uint8_t kRmXy = static_cast<uint8_t>(mlx::kCmdRm | mlx::kAxisXY);
const uint8_t kRmXyBytes = 4;            // X and Y words after the status
const float kRangeMargin = 1.25f;        // full scale must exceed range_ut by this factor
const uint8_t kModeBits = mlx::kStatusBurst | mlx::kStatusWoc;

int16_t clamp_i16(int32_t v) {
  if (v > 32767) return 32767;
  if (v < -32768) return -32768;
  return static_cast<int16_t>(v);
}

bool same_sensor_config(const SensorConfig& a, const SensorConfig& b) {
  return a.address == b.address && a.osr == b.osr && a.dig_filt == b.dig_filt &&
         a.range_ut == b.range_ut;
}

}  // namespace

Mlx90393Driver::Mlx90393Driver()
    : stale_limit_ms_(config_defaults().sup.stale_limit_ms),
      gain_(0),
      res_(0),
      period_ticks_(0),
      half_axis_us_(0),
      xy_time_us_(0),
      state_(State::kStart),
      faults_(0),
      now_us_(0),
      step_ns_(0),
      txns_(0),
      reset_ns_(0),
      fault_us_(0),
      sm_outstanding_(false),
      t_sample_us_(0),
      conv_end_ns_(0),
      errors_in_row_(0),
      init_restarts_(0),
      age_armed_(false),
      age_ref_us_(0),
      have_last_raw_(false),
      last_raw_x_(0),
      last_raw_y_(0),
      probe_value_(0),
      samples_(0),
      reinits_(0),
      not_ready_(0),
      errors_(0) {
  // The parameter table's defaults, so a driver that is stepped before
  // configure() still talks to a stock sensor sensibly.
  cfg_ = config_defaults().sensor;
  select_gain_res(cfg_.range_ut, &gain_, &res_);
  period_ticks_ = compute_period_ticks(cfg_);
  half_axis_us_ = mlx::tconvm_us(cfg_.osr, cfg_.dig_filt) / 2u;
  xy_time_us_ = mlx::sm_time_us(cfg_.osr, cfg_.dig_filt, 0, mlx::kAxisXY);
}

bool Mlx90393Driver::select_gain_res(float range_ut, uint8_t* gain_sel, uint8_t* res_sel) {
  if (!(range_ut > 0.0f) || !(range_ut < 1.0e9f)) return false;  // also rejects NaN and inf
  const float need = range_ut * kRangeMargin;
  bool found = false;
  float best = 0.0f;
  // RES outer, so on an exact tie the lower RES (plain signed decoding) wins.
  for (uint8_t r = 0; r < 4; ++r) {
    for (uint8_t g = 0; g < 8; ++g) {
      const float lsb = mlx::lsb_xy_ut(g, r);
      const float fs = static_cast<float>(mlx::full_scale_counts(r)) * lsb;
      if (fs >= need && (!found || lsb < best)) {
        found = true;
        best = lsb;
        *gain_sel = g;
        *res_sel = r;
      }
    }
  }
  return found;
}

bool Mlx90393Driver::config_valid(const SensorConfig& cfg) {
  if (cfg.address < 0x08 || cfg.address > 0x77) return false;  // reserved 7-bit addresses
  if (!mlx::osr_dig_filt_legal(cfg.osr, cfg.dig_filt)) return false;
  uint8_t g = 0;
  uint8_t r = 0;
  return select_gain_res(cfg.range_ut, &g, &r);
}

bool Mlx90393Driver::plan(const SensorConfig& cfg, Plan* out) {
  if (!config_valid(cfg)) return false;
  out->cfg = cfg;
  select_gain_res(cfg.range_ut, &out->gain_sel, &out->res);
  out->period_ticks = compute_period_ticks(cfg);
  out->half_axis_us = mlx::tconvm_us(cfg.osr, cfg.dig_filt) / 2u;
  out->xy_time_us = mlx::sm_time_us(cfg.osr, cfg.dig_filt, 0, mlx::kAxisXY);
  return true;
}

bool Mlx90393Driver::configure(const SensorConfig& cfg, uint16_t stale_limit_ms) {
  Plan p;
  return stale_limit_ms != 0 && plan(cfg, &p) && apply(p, stale_limit_ms);
}

bool Mlx90393Driver::apply(const Plan& p, uint16_t stale_limit_ms) {
  if (stale_limit_ms == 0) return false;
  stale_limit_ms_ = stale_limit_ms;
  if (same_sensor_config(p.cfg, cfg_)) return true;
  cfg_ = p.cfg;
  gain_ = p.gain_sel;
  res_ = p.res;
  period_ticks_ = p.period_ticks;
  half_axis_us_ = p.half_axis_us;
  xy_time_us_ = p.xy_time_us;
  // New settings reach the chip through a full initialisation; a faulted
  // driver keeps its retry schedule and uses them at the next attempt.
  if (state_ != State::kBackoff) state_ = State::kStart;
  sm_outstanding_ = false;
  age_armed_ = false;
  return true;
}

float Mlx90393Driver::lsb_xy_ut() const { return mlx::lsb_xy_ut(gain_, res_); }

uint16_t Mlx90393Driver::conf0() const { return mlx::conf0_word(gain_); }

uint16_t Mlx90393Driver::conf2() const { return mlx::conf2_word(cfg_.osr, cfg_.dig_filt, res_, 0); }

uint32_t Mlx90393Driver::stale_limit_us() const {
  const uint32_t limit = static_cast<uint32_t>(stale_limit_ms_) * 1000u;
  const uint32_t floor_us = (period_ticks_ + 1u) * kTickUs;
  return limit > floor_us ? limit : floor_us;
}

uint32_t Mlx90393Driver::compute_period_ticks(const SensorConfig& cfg) {
  // RM + SM in one step, the next RM once the conversion is done.
  const uint64_t sm_cmd_ns = mlx::i2c_transfer_ns(1, 1 + kRmXyBytes) + mlx::i2c_command_received_ns(1);
  const uint64_t ready_ns = sm_cmd_ns +
                            static_cast<uint64_t>(mlx::sm_time_us(cfg.osr, cfg.dig_filt, 0, mlx::kAxisXY) +
                                                  kReadyMarginUs) *
                                1000u;
  const uint64_t wait_ns = ready_ns - mlx::i2c_command_received_ns(1);
  const uint64_t tick_ns = static_cast<uint64_t>(kTickUs) * 1000u;
  return static_cast<uint32_t>((wait_ns + tick_ns - 1u) / tick_ns);
}

void Mlx90393Driver::fail(uint32_t bit) {
  // The newest cause replaces older ones: the bits say why the last attempt failed.
  faults_ = bit;
  init_restarts_ = 0;
  state_ = State::kBackoff;
  fault_us_ = now_us_;
  sm_outstanding_ = false;
  age_armed_ = false;
}

void Mlx90393Driver::restart_after_reset() {
  // The chip lost its registers (RS): set it up again at once. Not a fault by
  // itself; the stale bound still runs while streaming, and a chip that keeps
  // resetting during the initialisation itself is a persistent error.
  if (state_ != State::kStreaming && ++init_restarts_ >= kErrorLimit) {
    fail(kFaultSensorError);
    return;
  }
  state_ = State::kStart;
  sm_outstanding_ = false;
}

bool Mlx90393Driver::count_error() {
  ++errors_;
  if (++errors_in_row_ >= kErrorLimit) {
    fail(kFaultSensorError);
    return true;
  }
  return false;
}

bool Mlx90393Driver::txn(I2cBus& bus, const uint8_t* tx, uint8_t tx_len, uint8_t* rx, uint8_t rx_len) {
  const I2cStatus st = bus.transfer(cfg_.address, tx, tx_len, rx, rx_len);
  ++txns_;
  step_ns_ += mlx::i2c_transfer_ns(tx_len, rx_len);
  if (st == I2cStatus::kOk) return true;
  fail(st == I2cStatus::kNak ? kFaultSensorNak : kFaultSensorTimeout);
  return false;
}

bool Mlx90393Driver::write_reg(I2cBus& bus, uint8_t reg, uint16_t value) {
  const uint8_t tx[4] = {mlx::kCmdWr, static_cast<uint8_t>(value >> 8), static_cast<uint8_t>(value & 0xFF),
                         mlx::reg_addr_byte(reg)};
  uint8_t st = 0;
  if (!txn(bus, tx, 4, &st, 1)) return false;
  if (st & mlx::kStatusRs) {
    restart_after_reset();
    return false;
  }
  if (st & mlx::kStatusError) {
    ++errors_;
    fail(kFaultSensorError);
    return false;
  }
  return true;
}

bool Mlx90393Driver::read_reg(I2cBus& bus, uint8_t reg, uint16_t* value) {
  const uint8_t tx[2] = {mlx::kCmdRr, mlx::reg_addr_byte(reg)};
  uint8_t rx[3] = {0, 0, 0};
  if (!txn(bus, tx, 2, rx, 3)) return false;
  if (rx[0] & mlx::kStatusRs) {
    restart_after_reset();
    return false;
  }
  if (rx[0] & mlx::kStatusError) {
    ++errors_;
    fail(kFaultSensorError);
    return false;
  }
  if (mlx::status_data_bytes(rx[0]) != 2) {
    fail(kFaultSensorWrongId);  // it does not speak the MLX90393 framing
    return false;
  }
  *value = static_cast<uint16_t>((rx[1] << 8) | rx[2]);
  return true;
}

bool Mlx90393Driver::start_measurement(I2cBus& bus) {
  const uint32_t offset_ns = step_ns_;
  uint8_t st = 0;
  if (!txn(bus, &kSmXy, 1, &st, 1)) return false;
  if (st & mlx::kStatusRs) {
    restart_after_reset();
    return false;
  }
  if ((st & mlx::kStatusError) || !(st & mlx::kStatusSm) || (st & kModeBits)) {
    count_error();  // SM not accepted; tried again next step
    return false;
  }
  // Offsets from this step's start fit 32 bits, so the rounding to us is a
  // 32-bit divide (one instruction on the Cortex-M3), not a 64-bit library call.
  const uint32_t cmd_ns = offset_ns + mlx::i2c_command_received_ns(1);
  const uint32_t mid_ns = cmd_ns + (mlx::conversion_start_us(cfg_.osr, cfg_.dig_filt, 0, mlx::kAxisXY,
                                                             mlx::kAxisX) +
                                    mlx::tconvm_us(cfg_.osr, cfg_.dig_filt)) *
                                       1000u;
  t_sample_us_ = now_us_ + (mid_ns + 500u) / 1000u;
  conv_end_ns_ = now_us_ * 1000u + cmd_ns +
                 static_cast<uint64_t>(mlx::sm_time_us(cfg_.osr, cfg_.dig_filt, 0, mlx::kAxisXY)) * 1000u;
  sm_outstanding_ = true;
  return true;
}

bool Mlx90393Driver::read_measurement(I2cBus& bus, FieldSample* out, bool* got) {
  uint8_t rx[1 + kRmXyBytes] = {0, 0, 0, 0, 0};
  if (!txn(bus, &kRmXy, 1, rx, sizeof(rx))) return false;
  const uint8_t st = rx[0];
  if (st & mlx::kStatusRs) {
    restart_after_reset();
    return false;
  }
  if (st & mlx::kStatusError) {
    // Not ready yet, or already read. If nothing is running any more the
    // conversion was lost: start a new one; else read again next step.
    ++not_ready_;
    if (!(st & mlx::kStatusSm)) sm_outstanding_ = false;
    return false;
  }
  sm_outstanding_ = false;
  if ((st & kModeBits) || mlx::status_data_bytes(st) != kRmXyBytes) {
    count_error();
    return false;
  }
  errors_in_row_ = 0;
  const int16_t x = clamp_i16(mlx::decode_raw(static_cast<uint16_t>((rx[1] << 8) | rx[2]), res_));
  const int16_t y = clamp_i16(mlx::decode_raw(static_cast<uint16_t>((rx[3] << 8) | rx[4]), res_));
  const bool fresh = !have_last_raw_ || x != last_raw_x_ || y != last_raw_y_;
  have_last_raw_ = true;
  last_raw_x_ = x;
  last_raw_y_ = y;
  if (fresh) {
    age_ref_us_ = now_us_;
    faults_ = 0;  // a recovered sensor: fresh data after a successful initialisation
  }
  if (faults_ != 0) return true;  // frozen data while recovering are not samples
  const float lsb = lsb_xy_ut();
  if (out != nullptr) {
    out->raw_x = x;
    out->raw_y = y;
    out->bx_ut = static_cast<float>(x) * lsb;
    out->by_ut = static_cast<float>(y) * lsb;
    out->t_us = t_sample_us_;
  }
  ++samples_;
  *got = true;
  return true;
}

void Mlx90393Driver::do_init_step(I2cBus& bus) {
  switch (state_) {
    case State::kStart: {
      ++reinits_;
      sm_outstanding_ = false;
      errors_in_row_ = 0;
      // EX first: a chip left in burst/WOC rejects register access. Their
      // status bytes carry RS after a power-up; nothing to check yet.
      const uint8_t ex = mlx::kCmdEx;
      const uint8_t rt = mlx::kCmdRt;
      uint8_t st = 0;
      if (!txn(bus, &ex, 1, &st, 1)) return;
      if (!txn(bus, &rt, 1, &st, 1)) return;
      reset_ns_ = now_us_ * 1000u + step_ns_;  // the RT went out at the end of this step's bus time
      state_ = State::kWaitReset;
      return;
    }
    case State::kWaitReset:
      if (now_us_ * 1000u < reset_ns_ + static_cast<uint64_t>(kResetWaitUs) * 1000u) return;
      state_ = State::kWriteRegs;
      do_init_step(bus);  // the registers go out in this same step
      return;
    case State::kWriteRegs:
      if (!write_reg(bus, mlx::kRegConf0, conf0())) return;
      if (!write_reg(bus, mlx::kRegConf1, kConf1)) return;
      if (!write_reg(bus, mlx::kRegConf2, conf2())) return;
      state_ = State::kVerifyRegs;
      return;
    case State::kVerifyRegs: {
      const uint16_t want[3] = {conf0(), kConf1, conf2()};
      for (uint8_t r = 0; r < 3; ++r) {
        uint16_t got = 0;
        if (!read_reg(bus, r, &got)) return;
        if (got != want[r]) {
          fail(kFaultSensorWrongId);
          return;
        }
      }
      state_ = State::kProbe;
      return;
    }
    case State::kProbe: {
      // A pattern that changes per attempt, so a device that echoes a stale
      // value or ignores writes cannot pass by accident.
      probe_value_ = static_cast<uint16_t>(kProbePattern ^ static_cast<uint16_t>(reinits_ * 0x0101u));
      uint16_t got = 0;
      if (!write_reg(bus, mlx::kRegUserFirst, probe_value_)) return;
      if (!read_reg(bus, mlx::kRegUserFirst, &got)) return;
      if (got != probe_value_) {
        fail(kFaultSensorWrongId);
        return;
      }
      state_ = State::kFirstSm;
      return;
    }
    case State::kFirstSm:
      if (!start_measurement(bus)) return;
      state_ = State::kStreaming;
      init_restarts_ = 0;
      if (!age_armed_ || faults_ != 0) {
        // Fresh start (boot, new config, recovery): the age bound runs from here.
        age_armed_ = true;
        age_ref_us_ = now_us_;
      }
      return;
    case State::kStreaming:
    case State::kBackoff:
      return;
  }
}

void Mlx90393Driver::do_stream_step(I2cBus& bus, FieldSample* out, bool* got) {
  if (!sm_outstanding_) {
    restart_measurement(bus);
    return;
  }
  const uint64_t rm_cmd_ns = now_us_ * 1000u + step_ns_ + mlx::i2c_command_received_ns(1);
  if (rm_cmd_ns < conv_end_ns_ + static_cast<uint64_t>(kReadyMarginUs) * 1000u) {
    // Between samples: a NOP keeps a dead or stuck bus visible every tick.
    const uint8_t nop = mlx::kCmdNop;
    uint8_t st = 0;
    if (!txn(bus, &nop, 1, &st, 1)) return;
    if (st & mlx::kStatusRs) {
      restart_after_reset();
      return;
    }
    if ((st & mlx::kStatusError) || (st & kModeBits)) count_error();
    return;
  }
  read_measurement(bus, out, got);
  // The next SM right behind the RM keeps the pace (and is the timestamp's
  // reference); after a lost conversion (RM said idle) too.
  if (state_ == State::kStreaming && !sm_outstanding_) start_measurement(bus);
}

void Mlx90393Driver::restart_measurement(I2cBus& bus) {
  // After a rejected SM the chip may still be converting (an SM it accepted
  // but answered badly, or one we lost track of): let that finish first, or
  // every new SM would be rejected as busy.
  const uint8_t nop = mlx::kCmdNop;
  uint8_t st = 0;
  if (!txn(bus, &nop, 1, &st, 1)) return;
  if (st & mlx::kStatusRs) {
    restart_after_reset();
    return;
  }
  if ((st & mlx::kStatusError) || (st & kModeBits)) {
    count_error();
    return;
  }
  if (st & mlx::kStatusSm) return;
  start_measurement(bus);
}

bool Mlx90393Driver::step(I2cBus& bus, uint64_t now_us, FieldSample* out) {
  now_us_ = now_us;
  step_ns_ = 0;
  txns_ = 0;
  bool got = false;
  if (state_ == State::kBackoff) {
    if (now_us - fault_us_ < kRetryUs) return false;
    state_ = State::kStart;
  }
  if (state_ == State::kStreaming) {
    do_stream_step(bus, out, &got);
  } else {
    do_init_step(bus);
  }
  if (state_ != State::kBackoff && age_armed_ && now_us > age_ref_us_ &&
      now_us - age_ref_us_ > stale_limit_us()) {
    fail(kFaultSensorStale);
    got = false;
  }
  return got;
}

}  // namespace meeso
