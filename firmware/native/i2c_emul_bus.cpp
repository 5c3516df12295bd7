#include "i2c_emul_bus.h"

#include "mlx90393_regs.h"

namespace meeso {

I2cEmulBus::I2cEmulBus(const SimClock* clock)
    : clock_(clock),
      manual_now_ns_(0),
      bus_free_ns_(0),
      last_start_ns_(0),
      nak_all_(false),
      stuck_(false),
      sda_hold_clocks_(0),
      scl_released_(true),
      sda_released_(true),
      scl_pulses_(0),
      stops_(0),
      transfers_(0),
      naks_(0),
      timeouts_(0) {
  for (uint8_t i = 0; i < kMaxTargets; ++i) {
    slots_[i].addr = 0;
    slots_[i].target = nullptr;
  }
}

bool I2cEmulBus::attach(uint8_t addr7, I2cTarget* target) {
  if (target == nullptr || addr7 > 0x7F || find(addr7) != nullptr) return false;
  for (uint8_t i = 0; i < kMaxTargets; ++i) {
    if (slots_[i].target == nullptr) {
      slots_[i].addr = addr7;
      slots_[i].target = target;
      return true;
    }
  }
  return false;
}

void I2cEmulBus::detach(uint8_t addr7) {
  for (uint8_t i = 0; i < kMaxTargets; ++i) {
    if (slots_[i].target != nullptr && slots_[i].addr == addr7) slots_[i].target = nullptr;
  }
}

I2cTarget* I2cEmulBus::find(uint8_t addr7) const {
  for (uint8_t i = 0; i < kMaxTargets; ++i) {
    if (slots_[i].target != nullptr && slots_[i].addr == addr7) return slots_[i].target;
  }
  return nullptr;
}

void I2cEmulBus::sync_us(uint64_t t_us) { manual_now_ns_ = t_us * 1000u; }

uint64_t I2cEmulBus::bus_now_ns() const {
  const uint64_t now_ns = clock_ != nullptr ? clock_->now_us() * 1000u : manual_now_ns_;
  return now_ns > bus_free_ns_ ? now_ns : bus_free_ns_;
}

void I2cEmulBus::set_scl(bool release) {
  if (release && !scl_released_) {
    ++scl_pulses_;
    if (sda_hold_clocks_ > 0) --sda_hold_clocks_;  // one more bit clocked out of the held byte
  }
  scl_released_ = release;
}

void I2cEmulBus::set_sda(bool release) {
  if (release && !sda_released_ && scl_released_ && sda_high_ignoring_master()) ++stops_;
  sda_released_ = release;
}

bool I2cEmulBus::sda_high_ignoring_master() const { return !stuck_ && sda_hold_clocks_ == 0; }

bool I2cEmulBus::sda_high() { return sda_released_ && sda_high_ignoring_master(); }

I2cStatus I2cEmulBus::transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                               uint8_t rx_len) {
  ++transfers_;
  const uint64_t start = bus_now_ns();
  last_start_ns_ = start;
  if (stuck_ || sda_hold_clocks_ > 0) {
    // SDA held low (a short, or a target mid-byte): no START is possible; the
    // master gives up after about the transaction's own
    // length (a bounded timeout, so the caller's tick is not stretched).
    bus_free_ns_ = start + mlx::i2c_transfer_ns(tx_len, rx_len);
    ++timeouts_;
    return I2cStatus::kTimeout;
  }
  // An address NAK ends the transaction after the address byte.
  const uint64_t nak_ns = mlx::kI2cStartNs + mlx::kI2cByteNs + mlx::kI2cStopNs;
  I2cTarget* target = nak_all_ ? nullptr : find(addr7);
  if (target == nullptr) {
    bus_free_ns_ = start + nak_ns;
    ++naks_;
    return I2cStatus::kNak;
  }
  uint64_t t = start;
  if (tx_len > 0 || rx_len == 0) {
    if (!target->on_write(tx, tx_len, t + mlx::i2c_command_received_ns(tx_len))) {
      bus_free_ns_ = t + nak_ns;
      ++naks_;
      return I2cStatus::kNak;
    }
    t += mlx::i2c_phase_ns(tx_len);
  }
  if (rx_len > 0) {
    if (!target->on_read(rx, rx_len, t)) {
      bus_free_ns_ = t + nak_ns;
      ++naks_;
      return I2cStatus::kNak;
    }
    t += mlx::i2c_phase_ns(rx_len);
  }
  bus_free_ns_ = t;
  return I2cStatus::kOk;
}

}  // namespace meeso
