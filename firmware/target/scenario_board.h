// The board the scenario runner drives the firmware with, identical in the
// native and the Cortex-M3 builds: simulated clock, the emulated I2C bus with
// the register-level MLX90393 emulator, a TX capture with a fixed per-tick
// link budget, and a deterministic rotating-dipole field at the sensor.
//
// Bus calls go through MeteredBus so the benchmark can subtract the
// emulator's instructions from the firmware's tick cost.
#ifndef MEESO_TARGET_SCENARIO_BOARD_H
#define MEESO_TARGET_SCENARIO_BOARD_H

#include <stdint.h>

#include "board.h"
#include "i2c_emul_bus.h"
#include "mlx90393_emul.h"
#include "scenarios.h"
#include "sim_clock.h"

namespace scenario {

// The magnet angle program (frequency segments) and the field it produces at
// the sensor, plus stateless noise: the noise at a time depends only on the
// seed, the time and the axis, so it does not matter how often or in which
// order the emulator asks.
class DipoleField : public meeso::FieldSource {
 public:
  static const uint32_t kMaxSegments = 8;
  void reset(uint32_t seed, float freq_hz, float noise_ut);
  // From t_us on, turn at freq_hz (the angle is continuous at the switch).
  void set_freq(uint64_t t_us, float freq_hz);
  float theta_rad(uint64_t t_us) const;
  void field_at(uint64_t t_us, float* b3) override;

 private:
  struct Segment {
    uint64_t t0_us;
    float theta0_rad;
    float freq_hz;
  };
  float noise(uint64_t t_us, uint32_t axis) const;
  Segment seg_[kMaxSegments];
  uint32_t n_seg_;
  uint32_t seed_;
  float noise_ut_;
};

// Wraps the emulated bus; the time spent inside the emulator is excluded from
// the firmware's instruction count.
class MeteredBus : public meeso::I2cBus {
 public:
  explicit MeteredBus(meeso::I2cBus& inner) : inner_(inner), excluded_units_(0), calls_(0) {}
  meeso::I2cStatus transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                            uint8_t rx_len) override;
  uint32_t excluded_units() const { return excluded_units_; }
  uint32_t calls() const { return calls_; }

 private:
  meeso::I2cBus& inner_;
  uint32_t excluded_units_;
  uint32_t calls_;
};

class ScenarioBoard : public meeso::Board {
 public:
  // The link carries this many bytes per 1 ms tick (a USB-like 200 kB/s).
  static const uint32_t kLinkBytesPerTick = 200;
  static const uint32_t kTxCapture = 256;

  explicit ScenarioBoard(uint32_t seed);

  // Per tick, before the DAC edge.
  void advance_tick();
  // The bytes the firmware wrote since the last call (the runner logs them).
  uint32_t take_tx(const uint8_t** data);
  void fault(int native_fault, bool active);

  meeso::SimClock& clock() { return clock_; }
  DipoleField& field() { return field_; }
  MeteredBus& metered() { return metered_; }
  bool amp_enabled() const { return amp_; }
  bool reset_requested() const { return reset_requested_; }

  // Board
  uint64_t now_us() override { return clock_.now_us(); }
  meeso::I2cBus& sensor_bus() override { return metered_; }
  uint32_t tx_space() override;
  uint32_t tx_write(const uint8_t* data, uint32_t len) override;
  uint32_t link_bytes_per_s() override { return kLinkBytesPerTick * 1000u; }
  void set_amp_enable(bool on) override { amp_ = on; }
  // Not measured: a measured value would differ between the two builds.
  uint32_t last_tick_us() override { return 0; }
  uint32_t boot_id() override { return boot_id_; }
  void request_reset() override { reset_requested_ = true; }

 private:
  meeso::SimClock clock_;
  meeso::I2cEmulBus bus_;
  meeso::Mlx90393Emul emul_;
  MeteredBus metered_;
  DipoleField field_;
  uint8_t tx_[kTxCapture];
  uint32_t tx_used_;
  uint32_t tx_budget_;
  uint32_t boot_id_;
  bool amp_;
  bool reset_requested_;
};

}  // namespace scenario

#endif  // MEESO_TARGET_SCENARIO_BOARD_H
