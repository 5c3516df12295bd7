// Shared fixtures for the MLX90393 tests: a simulated clock, the emulated bus
// with the emulator at 0x0C, the driver, and a bus wrapper that lets a test
// rewrite responses to provoke the driver's status checks.
#ifndef MEESO_TESTS_TEST_MLX90393_RIG_H
#define MEESO_TESTS_TEST_MLX90393_RIG_H

#include <cmath>
#include <functional>
#include <vector>

#include "i2c_emul_bus.h"
#include "mlx90393_driver.h"
#include "mlx90393_emul.h"
#include "mlx90393_regs.h"
#include "sim_clock.h"

namespace meeso {
namespace testing_mlx {

// Forwards to another bus; `mutate` may change the status/data a command got.
class FilterBus : public I2cBus {
 public:
  explicit FilterBus(I2cBus& inner, const I2cEmulBus* timing = nullptr)
      : inner_(inner), timing_(timing) {}
  std::function<void(uint8_t cmd, uint8_t* rx, uint8_t rx_len)> mutate;
  std::function<I2cStatus(uint8_t cmd)> force_status;  // return kOk to pass through
  std::vector<uint8_t> commands;                       // first byte of every transfer
  std::vector<uint64_t> start_ns;                      // its bus start time (with `timing`)
  std::vector<uint8_t> last_tx;                        // the bytes of the current transfer
  I2cStatus transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                     uint8_t rx_len) override {
    const uint8_t cmd = tx_len > 0 ? tx[0] : 0xFF;
    commands.push_back(cmd);
    last_tx.assign(tx, tx + tx_len);
    if (force_status) {
      const I2cStatus forced = force_status(cmd);
      if (forced != I2cStatus::kOk) {
        start_ns.push_back(0);
        return forced;
      }
    }
    const I2cStatus st = inner_.transfer(addr7, tx, tx_len, rx, rx_len);
    start_ns.push_back(timing_ != nullptr ? timing_->last_start_ns() : 0);
    if (st == I2cStatus::kOk && mutate) mutate(cmd, rx, rx_len);
    return st;
  }

 private:
  I2cBus& inner_;
  const I2cEmulBus* timing_;
};

struct Rig {
  SimClock clock;
  I2cEmulBus bus{&clock};
  FilterBus filter{bus, &bus};
  Mlx90393Emul emul;
  Mlx90393Driver drv;
  FieldSample last{};
  uint64_t last_step_us = 0;
  uint32_t max_transfers_per_step = 0;
  uint64_t max_bus_ns_per_step = 0;  // modelled I2C time one step kept the bus busy

  explicit Rig(uint64_t seed = 1) : emul(seed) {
    bus.attach(Mlx90393Emul::kDefaultAddress, &emul);
    emul.set_noise_ut(1.0f);  // real chips never repeat X and Y for long
  }
  // One 1 ms tick: step the driver at the current time, then advance.
  bool tick() {
    last_step_us = clock.now_us();
    const size_t before_f = filter.commands.size();
    const bool got = drv.step(filter, clock.now_us(), &last);
    const uint32_t n = static_cast<uint32_t>(filter.commands.size() - before_f);
    if (n > max_transfers_per_step) max_transfers_per_step = n;
    const uint64_t t0_ns = last_step_us * 1000u;
    if (n > 0 && bus.bus_time_ns() > t0_ns && bus.bus_time_ns() - t0_ns > max_bus_ns_per_step) {
      max_bus_ns_per_step = bus.bus_time_ns() - t0_ns;
    }
    clock.advance_us(1000);
    return got;
  }
  // Ticks until the first sample (or -1 after max_ticks).
  int ticks_to_sample(int max_ticks) {
    for (int i = 1; i <= max_ticks; ++i) {
      if (tick()) return i;
    }
    return -1;
  }
  // Ticks until faults() has `bit` (or -1).
  int ticks_to_fault(uint32_t bit, int max_ticks) {
    for (int i = 1; i <= max_ticks; ++i) {
      tick();
      if (drv.faults() & bit) return i;
    }
    return -1;
  }
  int ticks_to_healthy_sample(int max_ticks) {
    for (int i = 1; i <= max_ticks; ++i) {
      if (tick() && drv.faults() == 0) return i;
    }
    return -1;
  }
};

// A field that rotates in the sensor's X/Y plane, evaluated exactly.
class RotatingField : public FieldSource {
 public:
  RotatingField(double amplitude_ut, double freq_hz) : amp_(amplitude_ut), freq_(freq_hz) {}
  void field_at(uint64_t t_us, float* b3) override {
    const double th = angle_at(static_cast<double>(t_us));
    b3[0] = static_cast<float>(amp_ * std::cos(th));
    b3[1] = static_cast<float>(amp_ * std::sin(th));
    b3[2] = 0.0f;
  }
  double angle_at(double t_us) const { return 2.0 * M_PI * freq_ * t_us * 1e-6; }

 private:
  double amp_;
  double freq_;
};

// A chip driven by hand on a clock-less bus: each command is sent at a chosen time
// (us), without the driver, to check the emulator against the datasheet.
struct HandChip {
  I2cEmulBus bus{nullptr};
  Mlx90393Emul emul;
  I2cStatus last = I2cStatus::kOk;
  explicit HandChip(uint64_t seed) : emul(seed) { bus.attach(0x0C, &emul); }

  // One command; returns the status byte, data bytes into *data.
  uint8_t cmd(uint64_t t_us, const uint8_t* tx, uint8_t tx_len, uint8_t* data = nullptr,
              uint8_t n = 0) {
    bus.sync_us(t_us);
    uint8_t rx[9] = {0};
    last = bus.transfer(0x0C, tx, tx_len, rx, static_cast<uint8_t>(1 + n));
    for (uint8_t i = 0; i < n; ++i) data[i] = rx[1 + i];
    return rx[0];
  }
  uint8_t one(uint64_t t_us, uint8_t c, uint8_t* data = nullptr, uint8_t n = 0) {
    return cmd(t_us, &c, 1, data, n);
  }
  uint8_t wr(uint64_t t_us, uint8_t reg, uint16_t v) {
    const uint8_t tx[4] = {mlx::kCmdWr, static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v),
                           mlx::reg_addr_byte(reg)};
    return cmd(t_us, tx, 4);
  }
  uint8_t rr(uint64_t t_us, uint8_t reg, uint16_t* v) {
    const uint8_t tx[2] = {mlx::kCmdRr, mlx::reg_addr_byte(reg)};
    uint8_t d[2] = {0, 0};
    const uint8_t st = cmd(t_us, tx, 2, d, 2);
    *v = static_cast<uint16_t>((d[0] << 8) | d[1]);
    return st;
  }
};

}  // namespace testing_mlx
}  // namespace meeso

#endif  // MEESO_TESTS_TEST_MLX90393_RIG_H
