#include "firmware.h"

#include <string.h>

#include "crc16.h"
#include "field_calibration.h"
#include "params.h"
#include "version.h"

namespace meeso {

namespace {
inline void compiler_fence() { __atomic_signal_fence(__ATOMIC_SEQ_CST); }

bool sensor_config_changed(const Config& a, const Config& b) {
  return a.sensor.address != b.sensor.address || a.sensor.osr != b.sensor.osr ||
         a.sensor.dig_filt != b.sensor.dig_filt || a.sensor.range_ut != b.sensor.range_ut ||
         a.sup.stale_limit_ms != b.sup.stale_limit_ms;
}

bool cal_changed(const CalConfig& a, const CalConfig& b) {
  return a.offset_x_ut != b.offset_x_ut || a.offset_y_ut != b.offset_y_ut || a.w_xx != b.w_xx ||
         a.w_xy != b.w_xy || a.w_yx != b.w_yx || a.w_yy != b.w_yy || a.zero_rad != b.zero_rad;
}

bool out_changed(const OutputConfig& a, const OutputConfig& b) {
  return a.cal_code_a != b.cal_code_a || a.cal_volts_a != b.cal_volts_a ||
         a.cal_code_b != b.cal_code_b || a.cal_volts_b != b.cal_volts_b || a.limit_v != b.limit_v;
}
}  // namespace

Firmware::Firmware(Board& board) : board_(board) { begin(); }

void Firmware::begin() {
  // Fresh parts, as after a power-up: a device reset must not inherit any state.
  driver_ = Mlx90393Driver();
  tracker_ = PhaseTracker();
  laws_ = VoltageLaws();
  output_ = OutputStage();
  loopback_.reset();
  supervisor_ = Supervisor();
  cfg_ = config_defaults();
  cal_state_ = cal_boot(board_.cal_flash(), &cfg_);  // the saved calibration, if any
  latency_us_ = latency_us_for_(cfg_);
  accepted_ = cfg_;
  mailbox_ = cfg_;
  mailbox_full_ = false;
  mailbox_clear_ = false;
  mailbox_out_ = false;
  forced_off_ = 0;
  forced_off_seen_ = 0;
  host_seen_ = 0;
  host_seen_ack_ = 0;
  last_host_us_ = board_.now_us();
  Mlx90393Driver::plan(cfg_.sensor, &staged_sensor_);
  driver_.apply(staged_sensor_, cfg_.sup.stale_limit_ms);
  tracker_.reset();
  laws_.reset();
  output_.configure(cfg_.out);
  staged_output_ = output_;
  supervisor_.reset();
  telemetry_.reset();
  reader_.reset();
  echo_prev_cr_ = false;
  memset(&last_, 0, sizeof last_);
  have_sample_ = false;
  next_code_ = output_.zero_code();
  v_cmd_v_ = 0.0f;
  theta_edge_rad_ = 0.0f;
  amp_on_ = false;
  board_.set_amp_enable(false);
  tick_count_ = 0;
  tele_countdown_ = 0;
  faults_for_events_ = 0;
  rx_head_ = 0;
  rx_tail_ = 0;
  rx_drops_ = 0;
  line_len_ = 0;
  line_sent_ = 0;
  line_[0] = '\0';
  banner_pending_ = true;
  reported_faults_ = 0;
  reset_after_tx_ = false;
  boot_id_ = board_.boot_id();
  port_name_ = board_.port_name();
}

// ---------------------------------------------------------------- tick ------

// Once per adopted change rather than per tick: a float multiply and a
// conversion are ~150 instructions in soft float.
uint32_t Firmware::latency_us_for_(const Config& c) {
  return static_cast<uint32_t>(c.law.latency_ms * 1000.0f + 0.5f);
}

void Firmware::adopt_(const Config& next, bool clear_latched) {
  if (next.mode != cfg_.mode) laws_.reset();  // a new law starts with an empty delay line
  if (sensor_config_changed(next, cfg_)) {
    driver_.apply(staged_sensor_, next.sup.stale_limit_ms);
    tracker_.reset();
    have_sample_ = false;
  } else if (cal_changed(next.cal, cfg_.cal)) {
    tracker_.reset();  // a new calibration moves theta: re-acquire rather than slew
  }
  // The new output stage was built by service() (OutputStage::configure costs
  // ~3200 instructions on the M3); the tick only copies it.
  if (mailbox_out_) output_ = staged_output_;
  if (next.tele.decimation != cfg_.tele.decimation) tele_countdown_ = 0;
  cfg_ = next;
  latency_us_ = latency_us_for_(cfg_);
  if (clear_latched) supervisor_.clear_latched();
}

// The steps of one tick. Each is called once per tick, from tick() only.

// A change posted by service() is adopted first, so the whole tick sees one config.
inline void Firmware::adopt_pending_() {
  tables_.adopt();  // a committed table runs from this tick on, whole
  if (mailbox_full_) {
    compiler_fence();
    adopt_(mailbox_, mailbox_clear_);
    compiler_fence();
    mailbox_full_ = false;
  }
}

// One driver step; a fresh sample moves the tracker.
inline bool Firmware::read_sensor_(uint64_t now_us) {
  FieldSample s;
  const bool fresh = driver_.step(board_.sensor_bus(), now_us, &s);
  if (fresh) {
    last_ = s;
    have_sample_ = true;
    tracker_.on_sample(field_angle_rad(cfg_.cal, s.bx_ut, s.by_ut), s.t_us);
  }
  if (!driver_.streaming()) have_sample_ = false;
  tracker_.on_tick(now_us);
  return fresh;
}

// The code computed now is written at the next edge, one tick from now;
// phase.latency_ms predicts further ahead for the sensor->IPMC delay.
inline void Firmware::predict_angle_(uint64_t now_us) {
  const uint64_t edge_us = now_us + kTickUs;
  theta_edge_rad_ = tracker_.predict_rad(edge_us + latency_us_);
}

// Faults, the host timeout (which switches the mode OFF) and overruns.
inline bool Firmware::supervise_(uint64_t now_us, uint32_t last_tick_us) {
  const uint32_t seen = host_seen_;
  if (seen != host_seen_ack_) {
    host_seen_ack_ = seen;
    last_host_us_ = now_us;
  }
  const bool energise = supervisor_.step(cfg_, driver_.faults(), now_us, last_host_us_,
                                         last_tick_us > kTickUs);
  if (supervisor_.host_timed_out() && cfg_.mode != Mode::kOff) {
    cfg_.mode = Mode::kOff;  // host gone: stay off until a new command
    cfg_.tele.decimation = 0;  // and stop telemetry nobody reads
    laws_.reset();
    forced_off_ = forced_off_ + 1u;
  }
  return energise;
}

// The law's volts for the next edge (every tick, so the delay line keeps time).
inline float Firmware::evaluate_law_(bool fresh, uint64_t now_us) {
  LawInputs in;
  in.theta_rad = theta_edge_rad_;
  in.locked = tracker_.lock() == LockState::kLocked;
  in.have_sample = have_sample_;
  in.axis_field_ut = cfg_.law.delay_axis ? last_.by_ut : last_.bx_ut;
  // DELAY places a midpoint crossing between two samples by their own
  // moments (1-3 ms before they reach the tick); differences of the low 32
  // bits are enough and keep the law's arithmetic 32-bit.
  // The sample's t_us is the X/Y boundary; the delay axis alone is dated by
  // the middle of its own window (+-TCONVM/2, 225 us by default).
  in.sample_fresh = fresh;
  const uint32_t t_sample = static_cast<uint32_t>(last_.t_us);
  in.sample_t_us = cfg_.law.delay_axis ? t_sample + driver_.half_axis_us()
                                       : t_sample - driver_.half_axis_us();
  in.now_us = static_cast<uint32_t>(now_us);
  in.sample_xy_us = driver_.xy_time_us();
  in.table = &tables_;
  return laws_.evaluate(cfg_, in);
}

// Clamp and calibrate into the next DAC code; 0 V and the amplifier off
// unless energised and in a mode.
inline void Firmware::drive_output_(float volts, bool energise) {
  const bool on = energise && cfg_.mode != Mode::kOff;
  if (!on) volts = 0.0f;
  float applied = 0.0f;
  next_code_ = output_.code_for(volts, &applied);
  v_cmd_v_ = applied;
  if (on != amp_on_) {
    amp_on_ = on;
    board_.set_amp_enable(on);
  }
  faults_for_events_ = supervisor_.active();
}

// A snapshot for service() every tele.decimation ticks (a copy, no formatting).
inline void Firmware::queue_telemetry_(uint32_t last_tick_us) {
  if (cfg_.tele.decimation == 0) return;
  if (tele_countdown_ == 0) {
    tele_countdown_ = cfg_.tele.decimation;
    TickSnapshot snap;
    snap.seq = 0;  // assigned by the queue
    snap.tick = tick_count_;
    snap.bx_ut = last_.bx_ut;
    snap.by_ut = last_.by_ut;
    snap.theta_rad = theta_edge_rad_;
    snap.freq_hz = tracker_.freq_hz();
    snap.lock = static_cast<uint8_t>(tracker_.lock());
    snap.mode = static_cast<uint8_t>(cfg_.mode);
    snap.v_cmd_v = v_cmd_v_;
    snap.dac_code = next_code_;
    snap.faults = supervisor_.active();
    snap.tick_us = last_tick_us;
    telemetry_.push(snap);
  }
  --tele_countdown_;
}

void Firmware::tick() {
  adopt_pending_();
  loopback_.on_tick(board_.loopback_code(), tick_count_);
  const uint64_t now_us = board_.now_us();
  const uint32_t last_tick_us = board_.last_tick_us();
  const bool fresh = read_sensor_(now_us);
  predict_angle_(now_us);
  const bool energise = supervise_(now_us, last_tick_us);
  const float volts = evaluate_law_(fresh, now_us);
  drive_output_(volts, energise);
  queue_telemetry_(last_tick_us);
  ++tick_count_;
}

// ------------------------------------------------------------- service ------

bool Firmware::rx_push(uint8_t byte) {
  const uint32_t head = rx_head_;
  if (head - rx_tail_ >= kRxBufferBytes) {
    rx_drops_ = rx_drops_ + 1u;
    return false;
  }
  rx_[head & (kRxBufferBytes - 1u)] = byte;
  compiler_fence();
  rx_head_ = head + 1u;
  return true;
}

const Config& Firmware::accepted_config() const { return accepted_; }

void Firmware::post_change(const Config& cfg, bool clear_latched) {
  // Only written while the mailbox is empty, so the tick never reads it half-built.
  mailbox_out_ = out_changed(cfg.out, accepted_.out);
  if (mailbox_out_) staged_output_.configure(cfg.out);
  // Planning the sensor costs ~10k instructions on the M3: here, never in the tick.
  // The table validated cfg.sensor, so plan() succeeds.
  if (sensor_config_changed(cfg, accepted_)) Mlx90393Driver::plan(cfg.sensor, &staged_sensor_);
  accepted_ = cfg;
  mailbox_ = cfg;
  mailbox_clear_ = clear_latched;
  compiler_fence();
  mailbox_full_ = true;
}

void Firmware::status(StatusView* out) const {
  out->lock = static_cast<uint8_t>(tracker_.lock());
  out->theta_rad = theta_edge_rad_;
  out->freq_hz = tracker_.freq_hz();
  out->v_cmd_v = v_cmd_v_;
  out->dac_code = next_code_;
  out->faults_active = supervisor_.active();
  out->faults_latched = supervisor_.latched();
  out->overruns = supervisor_.overruns();
  out->tele_drops = telemetry_.drops();
  out->rx_drops = rx_drops_;
  out->samples = driver_.samples();
  out->tick = tick_count_;
}

// Sends what is left of line_; true when the link took all of it.
bool Firmware::flush_tx_() {
  while (line_sent_ < line_len_) {
    const uint32_t space = board_.tx_space();
    if (space == 0) return false;
    uint32_t n = line_len_ - line_sent_;
    if (n > space) n = space;
    const uint32_t wrote = board_.tx_write(reinterpret_cast<const uint8_t*>(line_) + line_sent_, n);
    if (wrote == 0) return false;
    line_sent_ += wrote;
  }
  line_len_ = 0;
  line_sent_ = 0;
  if (reset_after_tx_) {
    reset_after_tx_ = false;
    board_.request_reset();
  }
  return true;
}

// Replies and events are never dropped: they wait in line_ (and hold back the
// next command) until the link takes them. Only whole lines are started.
bool Firmware::queue_line_() {
  line_sent_ = 0;
  if (board_.tx_space() < line_len_) return false;
  return flush_tx_();
}

void Firmware::queue_event_() {
  TextWriter w(line_, sizeof line_);
  const uint32_t now = faults_for_events_;
  if (banner_pending_) {
    banner_pending_ = false;
    w.put("! boot proto=");
    w.put_u32(kProtocolVersion);
    w.put(" fw=");
    w.put(kFirmwareVersion);
    w.put(" build=");
    w.put(MEESO_BUILD_ID);
    w.put(" boot=");
    w.put_hex(boot_id_, 8);
    w.put(" board=");
    w.put(MEESO_BOARD_NAME);
  } else if (now & ~reported_faults_) {
    w.put("! fault raised=");
    w.put_hex(now & ~reported_faults_, 1);
    w.put(" active=");
    w.put_hex(now, 1);
    reported_faults_ |= now;
  } else if (reported_faults_ & ~now) {
    w.put("! fault cleared=");
    w.put_hex(reported_faults_ & ~now, 1);
    w.put(" active=");
    w.put_hex(now, 1);
    reported_faults_ &= now;
  } else {
    return;
  }
  finish_line(w);
  line_len_ = static_cast<uint32_t>(w.size());
  queue_line_();
}

// term.echo, for a terminal that does not echo locally: what was typed goes back,
// Backspace as "\b \b" (erase on screen what the line reader erased), Ctrl-C as ^C
// and a new line. Best effort and never waits: an echo that does not fit the TX
// buffer now is dropped (a person retypes; a host never turns echo on).
void Firmware::echo_(uint8_t byte, size_t pending_before) {
  char out[4];
  uint32_t n = 0;
  if (byte == '\r' || byte == '\n') {
    if (!(byte == '\n' && echo_prev_cr_)) {
      out[0] = '\r';
      out[1] = '\n';
      n = 2;
    }
  } else if (byte == kKeyBackspace || byte == kKeyDelete) {
    if (pending_before > reader_.pending()) {
      out[0] = '\b';
      out[1] = ' ';
      out[2] = '\b';
      n = 3;
    }
  } else if (byte == kKeyInterrupt || byte == kKeyKillLine) {
    out[0] = '^';
    out[1] = byte == kKeyInterrupt ? 'C' : 'U';
    out[2] = '\r';
    out[3] = '\n';
    n = 4;
  } else if (byte >= 0x20 && byte < 0x7F) {
    out[0] = static_cast<char>(byte);
    n = 1;
  }
  echo_prev_cr_ = (byte == '\r');
  if (n != 0 && board_.tx_space() >= n) board_.tx_write(reinterpret_cast<const uint8_t*>(out), n);
}

void Firmware::handle_rx_() {
  while (rx_tail_ != rx_head_) {
    compiler_fence();
    const uint32_t tail = rx_tail_;
    const uint8_t byte = rx_[tail & (kRxBufferBytes - 1u)];
    compiler_fence();
    rx_tail_ = tail + 1u;
    const size_t pending_before = reader_.pending();
    const LineEvent ev = reader_.push(byte);
    if (accepted_.term.echo) echo_(byte, pending_before);
    if (ev == LineEvent::kNone) continue;
    TextWriter w(line_, sizeof line_);
    if (ev == LineEvent::kTooLong) {
      reply_too_long(reader_.data(), reader_.size(), w);
    } else {
      host_seen_ = host_seen_ + 1u;
      handle_line(*this, reader_.data(), reader_.size(), w);
    }
    line_len_ = static_cast<uint32_t>(w.size());
    queue_line_();
    return;  // one command per call keeps service() short
  }
}

void Firmware::service() {
  if (line_len_ != 0 && !flush_tx_()) return;
  if (forced_off_ != forced_off_seen_) {
    forced_off_seen_ = forced_off_;
    if (!mailbox_full_) {
      accepted_.mode = Mode::kOff;
      accepted_.tele.decimation = 0;
    }
  }
  queue_event_();
  if (line_len_ == 0) handle_rx_();
  // Telemetry: whatever the tick left; a frame the link cannot take whole is dropped.
  TickSnapshot snap;
  char frame[96];
  while (telemetry_.pop(&snap)) {
    if (line_len_ != 0) {
      telemetry_.count_link_drop();
      continue;
    }
    TextWriter w(frame, sizeof frame);
    format_telemetry(snap, w);
    finish_line(w);
    if (w.overflow() || board_.tx_space() < w.size()) {
      telemetry_.count_link_drop();
      continue;
    }
    board_.tx_write(reinterpret_cast<const uint8_t*>(frame), static_cast<uint32_t>(w.size()));
  }
}

}  // namespace meeso
