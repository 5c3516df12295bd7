#include "mlx90393_emul.h"

#include "splitmix64.h"

namespace meeso {

namespace {

// Half away from zero, in float, with the int conversion guarded: the same
// bits on every IEEE-754 single-precision implementation.
int32_t round_counts(float x) {
  if (!(x == x)) return 0;
  if (x > 40000.0f) return 40000;
  if (x < -40000.0f) return -40000;
  return static_cast<int32_t>(x >= 0.0f ? x + 0.5f : x - 0.5f);
}

uint16_t quantize(float b_ut, float lsb_ut, uint8_t res, bool tcmp) {
  return mlx::encode_raw(round_counts(b_ut / lsb_ut), res, tcmp);
}

// Contents of the Melexis area (0x20..0x3F): factory data the datasheet does
// not publish [assumption: a fixed pattern], except the reference temperature
// word at 0x24, set so that RIOT's formula (35 degC + (T - TREF) / 45.2) and
// the 46244-at-25-degC formula agree.
uint16_t melexis_word(uint8_t reg) {
  if (reg == mlx::kRegTref) {
    return static_cast<uint16_t>(mlx::kTempRaw25C + 452u);  // 10 degC x 45.2 LSB/degC
  }
  return static_cast<uint16_t>(0x3900u + reg * 0x0101u);
}

}  // namespace

Mlx90393Emul::Mlx90393Emul(uint64_t seed)
    : source_(nullptr), ring_count_(0), ring_head_(0), noise_rms_ut_(0.0f), temp_c_(25.0f), rng_(seed) {
  for (uint8_t r = 0; r < mlx::kRegCount; ++r) nv_[r] = r < mlx::kRegCustomerCount ? 0 : melexis_word(r);
  nv_[mlx::kRegConf0] = mlx::kConf0Default;
  nv_[mlx::kRegConf1] = mlx::kConf1Default;
  nv_[mlx::kRegConf2] = mlx::kConf2Default;
  commands_ = 0;
  for (uint8_t i = 0; i < 16; ++i) by_opcode_[i] = 0;
  conversions_ = 0;
  errors_ = 0;
  not_ready_ = 0;
  double_reads_ = 0;
  resets_ = 0;
  busy_naks_ = 0;
  forbidden_ = 0;
  unsupported_ = 0;
  busy_until_ns_ = 0;
  stale_ = false;
  wrong_id_ = false;
  have_frozen_ = false;
  for (uint8_t i = 0; i < 4; ++i) frozen_[i] = 0;
  powered_ = true;
  power_up();
}

void Mlx90393Emul::reset_state(bool by_rt) {
  for (uint8_t r = 0; r < mlx::kRegCount; ++r) regs_[r] = nv_[r];
  mode_ = Mode::kIdle;
  sm_active_ = false;
  conv_read_ = false;
  conv_ = capture(0, 0);
  burst_t0_ns_ = 0;
  burst_last_read_ = 0;
  resp_len_ = 0;
  // RS marks the answer to RT only; a power-up or a supply glitch leaves no
  // trace in the status byte (A3), which is why the driver checks a register.
  rs_pending_ = by_rt;
  ++resets_;
}

void Mlx90393Emul::power_up() {
  powered_ = true;
  busy_until_ns_ = 0;
  reset_state(false);
}

void Mlx90393Emul::reseed(uint64_t seed) { rng_ = seed; }

void Mlx90393Emul::set_noise_ut(float rms_ut) { noise_rms_ut_ = (rms_ut > 0.0f) ? rms_ut : 0.0f; }

void Mlx90393Emul::set_field_ut(uint64_t t_us, float bx_ut, float by_ut, float bz_ut) {
  if (ring_count_ > 0) {
    const uint8_t newest = static_cast<uint8_t>((ring_head_ + ring_count_ - 1) % kHistory);
    if (t_us == ring_[newest].t_us) {
      ring_[newest].b[0] = bx_ut;
      ring_[newest].b[1] = by_ut;
      ring_[newest].b[2] = bz_ut;
      return;
    }
    if (t_us < ring_[newest].t_us) ring_count_ = 0;  // time went back: a new scenario
  }
  uint8_t slot;
  if (ring_count_ < kHistory) {
    slot = static_cast<uint8_t>((ring_head_ + ring_count_) % kHistory);
    ++ring_count_;
  } else {
    slot = ring_head_;
    ring_head_ = static_cast<uint8_t>((ring_head_ + 1) % kHistory);
  }
  ring_[slot].t_us = t_us;
  ring_[slot].b[0] = bx_ut;
  ring_[slot].b[1] = by_ut;
  ring_[slot].b[2] = bz_ut;
}

void Mlx90393Emul::field_at_ns(uint64_t t_ns, float* b3) {
  if (source_ != nullptr) {
    source_->field_at((t_ns + 500u) / 1000u, b3);
    return;
  }
  b3[0] = b3[1] = b3[2] = 0.0f;
  if (ring_count_ == 0) return;
  const FieldPoint& oldest = ring_[ring_head_];
  const FieldPoint& newest = ring_[(ring_head_ + ring_count_ - 1) % kHistory];
  const FieldPoint* p = &oldest;
  if (t_ns >= newest.t_us * 1000u) {
    p = &newest;
  } else if (t_ns > oldest.t_us * 1000u) {
    for (uint8_t i = 0; i + 1 < ring_count_; ++i) {
      const FieldPoint& a = ring_[(ring_head_ + i) % kHistory];
      const FieldPoint& b = ring_[(ring_head_ + i + 1) % kHistory];
      if (t_ns < b.t_us * 1000u) {
        const float frac = static_cast<float>(t_ns - a.t_us * 1000u) /
                           static_cast<float>((b.t_us - a.t_us) * 1000u);
        for (uint8_t k = 0; k < 3; ++k) b3[k] = a.b[k] + (b.b[k] - a.b[k]) * frac;
        return;
      }
    }
  }
  for (uint8_t k = 0; k < 3; ++k) b3[k] = p->b[k];
}

uint64_t Mlx90393Emul::next_random() { return splitmix64_next(&rng_); }

float Mlx90393Emul::gaussian() {
  // Irwin-Hall: the sum of 12 uniforms has unit variance and is close to
  // normal (tails cut at 6 sigma); integer sum, one exact int->float step.
  int32_t sum = 0;
  for (uint8_t i = 0; i < 3; ++i) {
    const uint64_t r = next_random();
    sum += static_cast<int32_t>(r & 0xFFFF) + static_cast<int32_t>((r >> 16) & 0xFFFF) +
           static_cast<int32_t>((r >> 32) & 0xFFFF) + static_cast<int32_t>((r >> 48) & 0xFFFF);
  }
  return static_cast<float>(sum - 393210) / 65536.0f;  // 12 * 32767.5 = mean of the sum
}

Mlx90393Emul::Conversion Mlx90393Emul::capture(uint64_t t_cmd_ns, uint8_t zyxt) const {
  Conversion c;
  c.t_cmd_ns = t_cmd_ns;
  c.zyxt = zyxt;
  c.gain = static_cast<uint8_t>((regs_[mlx::kRegConf0] & mlx::kGainMask) >> mlx::kGainShift);
  const uint16_t r2 = regs_[mlx::kRegConf2];
  c.osr = static_cast<uint8_t>(r2 & mlx::kOsrMask);
  c.dig_filt = static_cast<uint8_t>((r2 & mlx::kDigFiltMask) >> mlx::kDigFiltShift);
  c.osr2 = static_cast<uint8_t>((r2 & mlx::kOsr2Mask) >> mlx::kOsr2Shift);
  c.hallconf = static_cast<uint8_t>(regs_[mlx::kRegConf0] & mlx::kHallconfMask);
  c.tcmp = (regs_[mlx::kRegConf1] & mlx::kTcmpEnBit) != 0;
  c.res[0] = static_cast<uint8_t>((r2 >> mlx::kResXShift) & mlx::kResMask);
  c.res[1] = static_cast<uint8_t>((r2 >> mlx::kResYShift) & mlx::kResMask);
  c.res[2] = static_cast<uint8_t>((r2 >> mlx::kResZShift) & mlx::kResMask);
  return c;
}

void Mlx90393Emul::note_conversion(const Conversion& c) {
  // The datasheet forbids these pairs without saying what the chip then does;
  // the emulator converts anyway and counts, so tests can see who asked.
  if (!mlx::osr_dig_filt_legal(c.osr, c.dig_filt)) ++forbidden_;
  if (!mlx::hallconf_documented(c.hallconf)) ++unsupported_;
}

uint64_t Mlx90393Emul::conversion_ns(const Conversion& c) const {
  return static_cast<uint64_t>(mlx::sm_time_us(c.osr, c.dig_filt, c.osr2, c.zyxt)) * 1000u;
}

uint64_t Mlx90393Emul::burst_period_ns() const {
  const uint64_t interval =
      static_cast<uint64_t>(regs_[mlx::kRegConf1] & mlx::kBurstRateMask) * 20000000u;
  const uint64_t conv = conversion_ns(conv_);
  return interval > conv ? interval : conv;
}

void Mlx90393Emul::compute_words(const Conversion& c, uint16_t* words) {
  static const uint8_t kAxes[3] = {mlx::kAxisX, mlx::kAxisY, mlx::kAxisZ};
  const int32_t temp = 46244 + round_counts((temp_c_ - 25.0f) * mlx::kTempLsbPerDegC);
  words[0] = static_cast<uint16_t>(temp < 0 ? 0 : (temp > 0xFFFF ? 0xFFFF : temp));
  const uint32_t tconvm = mlx::tconvm_us(c.osr, c.dig_filt);
  for (uint8_t k = 0; k < 3; ++k) {
    words[1 + k] = 0;
    if ((c.zyxt & kAxes[k]) == 0) continue;
    // Each axis sees the field at the middle of its own conversion window.
    const uint64_t mid_ns =
        c.t_cmd_ns +
        static_cast<uint64_t>(mlx::conversion_start_us(c.osr, c.dig_filt, c.osr2, c.zyxt, kAxes[k])) *
            1000u +
        static_cast<uint64_t>(tconvm) * 500u;
    float b[3];
    field_at_ns(mid_ns, b);
    float v = b[k];
    if (noise_rms_ut_ > 0.0f) v += noise_rms_ut_ * gaussian();
    const float lsb = mlx::lsb_ut(c.hallconf, k == 2, c.gain, c.res[k]);
    words[1 + k] = quantize(v, lsb, c.res[k], c.tcmp);
  }
  if (stale_) {
    // Frozen: the first conversion after the fault sets the words forever.
    if (!have_frozen_) {
      for (uint8_t i = 0; i < 4; ++i) frozen_[i] = words[i];
      have_frozen_ = true;
    }
    for (uint8_t i = 0; i < 4; ++i) words[i] = frozen_[i];
  }
}

uint8_t Mlx90393Emul::status_bits(uint64_t t_ns) const {
  uint8_t s = 0;
  if (mode_ == Mode::kBurst) s |= mlx::kStatusBurst;
  if (mode_ == Mode::kWoc) s |= mlx::kStatusWoc;
  if (mode_ == Mode::kIdle && sm_active_ && t_ns < conv_.t_cmd_ns + conversion_ns(conv_)) {
    s |= mlx::kStatusSm;
  }
  return s;
}

void Mlx90393Emul::respond(uint8_t status, const uint16_t* words, uint8_t n_words) {
  if (rs_pending_) {
    status |= mlx::kStatusRs;
    rs_pending_ = false;
  }
  status = static_cast<uint8_t>(status & ~mlx::kStatusDMask);
  if (n_words > 0) status |= mlx::status_d_for_bytes(static_cast<uint8_t>(2u * n_words));
  if (status & mlx::kStatusError) ++errors_;
  resp_[0] = status;
  for (uint8_t i = 0; i < n_words; ++i) {
    resp_[1 + 2 * i] = static_cast<uint8_t>(words[i] >> 8);
    resp_[2 + 2 * i] = static_cast<uint8_t>(words[i] & 0xFF);
  }
  resp_len_ = static_cast<uint8_t>(1u + 2u * n_words);
}

void Mlx90393Emul::cmd_sm(uint8_t zyxt, uint64_t t_ns, uint8_t* status) {
  if (zyxt == 0) {
    zyxt = static_cast<uint8_t>((regs_[mlx::kRegConf1] & mlx::kBurstSelMask) >> mlx::kBurstSelShift);
  }
  const bool running = (*status & mlx::kStatusSm) != 0;
  if (mode_ != Mode::kIdle || running || zyxt == 0) {
    *status |= mlx::kStatusError;  // a rejected mode change: SM bit stays 0 (or shows the old run)
    return;
  }
  conv_ = capture(t_ns, zyxt);
  note_conversion(conv_);
  sm_active_ = true;
  conv_read_ = false;
  ++conversions_;
  *status |= mlx::kStatusSm;
}

void Mlx90393Emul::cmd_sb(uint8_t zyxt, uint64_t t_ns, uint8_t* status) {
  if (zyxt == 0) {
    zyxt = static_cast<uint8_t>((regs_[mlx::kRegConf1] & mlx::kBurstSelMask) >> mlx::kBurstSelShift);
  }
  if (mode_ != Mode::kIdle || (*status & mlx::kStatusSm) != 0 || zyxt == 0) {
    *status |= mlx::kStatusError;
    return;
  }
  mode_ = Mode::kBurst;
  conv_ = capture(t_ns, zyxt);
  note_conversion(conv_);
  sm_active_ = false;
  burst_t0_ns_ = t_ns;
  burst_last_read_ = 0;
  *status = static_cast<uint8_t>((*status & ~mlx::kStatusSm) | mlx::kStatusBurst);
}

void Mlx90393Emul::cmd_rm(uint8_t zyxt, uint64_t t_ns) {
  uint8_t status = status_bits(t_ns);
  if (zyxt == 0) {
    zyxt = static_cast<uint8_t>((regs_[mlx::kRegConf1] & mlx::kBurstSelMask) >> mlx::kBurstSelShift);
  }
  Conversion c = conv_;
  bool ready = false;
  if (mode_ == Mode::kBurst) {
    const uint64_t t_conv = conversion_ns(conv_);
    if (t_ns >= burst_t0_ns_ + t_conv) {
      const uint64_t k = (t_ns - burst_t0_ns_ - t_conv) / burst_period_ns();
      if (k + 1 == burst_last_read_) {
        ++double_reads_;
      } else {
        c.t_cmd_ns = burst_t0_ns_ + k * burst_period_ns();
        burst_last_read_ = k + 1;
        ++conversions_;
        ready = true;
      }
    } else {
      ++not_ready_;
    }
  } else if (!sm_active_ || t_ns < conv_.t_cmd_ns + conversion_ns(conv_)) {
    ++not_ready_;  // nothing measured yet, or the conversion is still running
  } else if (conv_read_) {
    ++double_reads_;
  } else {
    conv_read_ = true;
    ready = true;
  }
  const uint8_t want = static_cast<uint8_t>(zyxt & c.zyxt);
  if (!ready || want == 0) {
    respond(static_cast<uint8_t>(status | mlx::kStatusError), nullptr, 0);
    return;
  }
  uint16_t all[4];
  compute_words(c, all);
  uint16_t words[4];
  uint8_t n = 0;
  static const uint8_t kOrder[4] = {mlx::kAxisT, mlx::kAxisX, mlx::kAxisY, mlx::kAxisZ};
  for (uint8_t i = 0; i < 4; ++i) {
    if (want & kOrder[i]) words[n++] = all[i];
  }
  respond(status, words, n);
}

void Mlx90393Emul::garbage_response(const uint8_t* tx, uint8_t tx_len) {
  // Some other chip: it acks, ignores what it is told and answers a fixed
  // pattern that no MLX90393 register round trip would produce.
  (void)tx;
  (void)tx_len;
  resp_[0] = 0x00;
  for (uint8_t i = 1; i < sizeof(resp_); ++i) resp_[i] = (i & 1u) ? 0xA5 : 0x5A;
  resp_len_ = sizeof(resp_);
}

bool Mlx90393Emul::on_write(const uint8_t* tx, uint8_t tx_len, uint64_t t_ns) {
  if (!powered_) return false;
  if (t_ns < busy_until_ns_) {
    ++busy_naks_;  // still resetting / storing: not even the address is acknowledged
    return false;
  }
  if (tx_len == 0) return true;  // address probe: no command
  ++commands_;
  ++by_opcode_[(tx[0] >> 4) & 0xF];
  if (wrong_id_) {
    garbage_response(tx, tx_len);
    return true;
  }
  const uint8_t opcode = static_cast<uint8_t>(tx[0] & mlx::kOpcodeMask);
  const uint8_t arg = static_cast<uint8_t>(tx[0] & 0x0F);
  uint8_t status = status_bits(t_ns);
  const bool idle = mode_ == Mode::kIdle;
  switch (opcode) {
    case mlx::kCmdNop:
      if (arg != 0) status |= mlx::kStatusError;
      break;
    case mlx::kCmdSm:
      cmd_sm(arg, t_ns, &status);
      break;
    case mlx::kCmdSb:
      cmd_sb(arg, t_ns, &status);
      break;
    case mlx::kCmdSwoc:
      if (!idle || (status & mlx::kStatusSm)) {
        status |= mlx::kStatusError;
      } else {
        mode_ = Mode::kWoc;
        status |= mlx::kStatusWoc;
      }
      break;
    case mlx::kCmdRm:
      cmd_rm(arg, t_ns);
      return true;
    case mlx::kCmdRr: {
      // Every address byte names a register (reg << 2 covers 0x00..0x3F),
      // the Melexis area included.
      const uint8_t reg = tx_len >= 2 ? static_cast<uint8_t>(tx[1] >> 2) : mlx::kRegCount;
      if (!idle || reg >= mlx::kRegCount) {
        status |= mlx::kStatusError;  // register access outside idle is rejected (A4)
        break;
      }
      respond(status, &regs_[reg], 1);
      return true;
    }
    case mlx::kCmdWr: {
      const uint8_t reg = tx_len >= 4 ? static_cast<uint8_t>(tx[3] >> 2) : mlx::kRegCount;
      if (!idle || reg >= mlx::kRegCustomerCount) {
        status |= mlx::kStatusError;  // the Melexis area is not writable
        break;
      }
      regs_[reg] = static_cast<uint16_t>((tx[1] << 8) | tx[2]);
      break;
    }
    case mlx::kCmdEx:
      mode_ = Mode::kIdle;
      sm_active_ = false;
      status = 0;
      break;
    case mlx::kCmdHr:
    case mlx::kCmdHs:
      if (!idle) {
        status |= mlx::kStatusError;
        break;
      }
      for (uint8_t r = 0; r < mlx::kRegCustomerCount; ++r) {
        if (opcode == mlx::kCmdHr) {
          regs_[r] = nv_[r];
        } else {
          nv_[r] = regs_[r];
        }
      }
      if (opcode == mlx::kCmdHs) {
        busy_until_ns_ = t_ns + static_cast<uint64_t>(mlx::kHsBusyUs) * 1000u;
      }
      break;
    case mlx::kCmdRt:
      reset_state(true);
      busy_until_ns_ = t_ns + static_cast<uint64_t>(mlx::kRtBusyUs) * 1000u;
      status = 0;
      break;
    default:
      status |= mlx::kStatusError;  // acked like every byte (A1), but rejected
      break;
  }
  respond(status, nullptr, 0);
  return true;
}

bool Mlx90393Emul::on_read(uint8_t* rx, uint8_t rx_len, uint64_t t_ns) {
  (void)t_ns;
  if (!powered_) return false;
  for (uint8_t i = 0; i < rx_len; ++i) rx[i] = i < resp_len_ ? resp_[i] : 0xFF;
  return true;
}

void Mlx90393Emul::set_fault(EmulFault fault, bool active) {
  switch (fault) {
    case EmulFault::kStale:
      stale_ = active;
      have_frozen_ = false;
      break;
    case EmulFault::kWrongId:
      wrong_id_ = active;
      break;
    case EmulFault::kSensorReset:
      if (active && powered_) reset_state(false);
      break;
    case EmulFault::kUnplug:
      if (active) {
        powered_ = false;
      } else if (!powered_) {
        power_up();
      }
      break;
    case EmulFault::kNak:
    case EmulFault::kStuckBus:
      break;  // bus level
  }
}

bool apply_native_fault(I2cEmulBus& bus, Mlx90393Emul& emul, int fault, bool active) {
  switch (fault) {
    case static_cast<int>(EmulFault::kNak):
      bus.set_nak_all(active);
      return true;
    case static_cast<int>(EmulFault::kStuckBus):
      bus.set_stuck(active);
      return true;
    case static_cast<int>(EmulFault::kStale):
    case static_cast<int>(EmulFault::kWrongId):
    case static_cast<int>(EmulFault::kSensorReset):
    case static_cast<int>(EmulFault::kUnplug):
      emul.set_fault(static_cast<EmulFault>(fault), active);
      return true;
    default:
      return false;
  }
}

}  // namespace meeso
