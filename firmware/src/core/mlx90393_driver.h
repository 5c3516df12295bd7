// MLX90393 driver: a non-blocking state machine over I2cBus, one step per
// 1 ms tick, each step a few short transactions at most (never a wait).
//
// Measurement: triggered single measurements (SM) of X and Y, paced by the
// driver. When the previous conversion is due (SM time from the datasheet
// formula, mlx90393_regs.h), a step does RM (read it) then SM (start the next);
// every other step polls the status with a NOP, so a NAK, an unplug or a stuck
// bus is seen in the first step after it happens. At OSR 0 / DIG_FILT 2 an
// X+Y SM from idle takes 1718 us, so a sample arrives every 2 ticks (500 Hz).
//
// Timestamp convention (FieldSample::t_us): the middle of the X+Y conversion
// window, i.e. the instant X ends and Y begins:
//   t_us = t_cmd + TSTBY + TACTIVE + TCONVM      (X starts at t_cmd + TSTBY + TACTIVE)
// where t_cmd is when the chip had the whole SM command: now_us of the step
// plus the modelled duration of the transactions before it in that step plus
// the SM's own write bytes (I2C model in mlx90393_regs.h). X is sampled half a
// TCONVM before t_us and Y half a TCONVM after, so for a field rotating at a
// steady rate the angle atan2(By, Bx) corresponds, to first order, to t_us
// (no mean bias). On the Due, ISR entry and TWI software overhead (a few us)
// are not modelled; that is < 0.01 degree at 4 Hz.
//
// Status checks on every response: RS (the chip reset: re-initialise), ERROR,
// the mode bits (SM accepted; never BURST/WOC), D1:D0 against the expected
// byte count. Faults map to kFaultSensor* (the contract's fault bits):
//   NAK                            -> kFaultSensorNak
//   timeout or bus error           -> kFaultSensorTimeout (the bus itself misbehaves)
//   register/test-pattern mismatch -> kFaultSensorWrongId
//   kErrorLimit ERROR answers in a row (or a failed init write) -> kFaultSensorError
//   no changed X/Y pair for longer than stale_limit_us() (frozen data, or RM
//   never ready) -> kFaultSensorStale
// After a fault the driver retries the whole initialisation every kRetryUs;
// the active bits clear with the first fresh (changed) sample after that.
// Init: EX, RT, wait >= kResetWaitUs, WR registers 0..2, RR them back, WR+RR a
// test pattern in user register 0x0A, then the first SM.
#ifndef MEESO_CORE_MLX90393_DRIVER_H
#define MEESO_CORE_MLX90393_DRIVER_H

#include <stdint.h>

#include "config.h"
#include "i2c_bus.h"

namespace meeso {

struct FieldSample {
  float bx_ut;    // sensor X field
  float by_ut;    // sensor Y field
  int16_t raw_x;  // raw codes after decoding to signed (for the stale check and telemetry)
  int16_t raw_y;
  uint64_t t_us;  // time the sample represents (middle of the X+Y conversion window)
};

class Mlx90393Driver {
 public:
  enum class State : uint8_t {
    kStart,       // next step: EX + RT
    kWaitReset,   // waiting kResetWaitUs after RT (no bus traffic)
    kWriteRegs,   // WR registers 0..2
    kVerifyRegs,  // RR registers 0..2
    kProbe,       // WR + RR the test pattern
    kFirstSm,     // first SM after the reset
    kStreaming,   // RM + SM / NOP polling
    kBackoff,     // faulted; retry at fault time + kRetryUs
  };

  static const uint32_t kResetWaitUs = 2000;  // after RT (A2: TY waits 2 ms; POR <= 1.6 ms)
  static const uint32_t kRetryUs = 50000;     // re-initialisation period after a fault
  static const uint32_t kReadyMarginUs = 10;  // read a little after the computed data-ready time
  static const uint8_t kErrorLimit = 3;       // consecutive ERROR answers -> kFaultSensorError
  static const uint16_t kConf1 = 0x0180;      // BURST_SEL = X|Y; everything else off
  static const uint16_t kProbePattern = 0xA53C;

  // Everything derived from a SensorConfig. Working it out costs ~10k
  // Cortex-M3 instructions (a float search over gain/resolution and 64-bit
  // timing arithmetic), so the firmware plans in service() and the tick only
  // applies the finished plan.
  struct Plan {
    SensorConfig cfg;
    uint8_t gain_sel;
    uint8_t res;
    uint32_t period_ticks;
    uint32_t half_axis_us;  // half of one axis's conversion window (TCONVM / 2)
    uint32_t xy_time_us;    // one X+Y single measurement from idle (datasheet SM time)
  };

  Mlx90393Driver();
  // Returns false (and changes nothing) for an illegal configuration.
  static bool plan(const SensorConfig& cfg, Plan* out);
  // Cheap: adopts a plan made by plan(). Returns false for stale_limit_ms 0.
  bool apply(const Plan& plan, uint16_t stale_limit_ms);
  // plan() + apply(), for set-up code and tests.
  bool configure(const SensorConfig& cfg, uint16_t stale_limit_ms);
  static bool config_valid(const SensorConfig& cfg);
  // Smallest XY LSB whose full scale is >= 1.25 x range_ut (false: none).
  static bool select_gain_res(float range_ut, uint8_t* gain_sel, uint8_t* res_sel);
  // One step per 1 ms tick. Returns true and fills *out when a fresh sample arrived.
  bool step(I2cBus& bus, uint64_t now_us, FieldSample* out);
  uint32_t faults() const { return faults_; }  // active kFaultSensor* bits; 0 = healthy
  bool streaming() const { return state_ == State::kStreaming && faults_ == 0; }
  uint32_t samples() const { return samples_; }
  uint32_t reinits() const { return reinits_; }
  uint32_t sample_period_ticks() const { return period_ticks_; }
  // X is measured this long before FieldSample::t_us and Y this long after: a
  // law that uses one axis alone (DELAY) dates it by its own window.
  uint32_t half_axis_us() const { return half_axis_us_; }
  // One X+Y single measurement from idle: with a tick's pacing, the regular
  // time between two samples (a law tells a gap from it).
  uint32_t xy_time_us() const { return xy_time_us_; }
  float lsb_xy_ut() const;
  // The age bound actually applied: stale_limit_ms, but at least one sample
  // period plus one tick, so a slow OSR/DIG_FILT setting cannot fault on
  // every sample.
  uint32_t stale_limit_us() const;

  // Diagnostics.
  State state() const { return state_; }
  uint8_t gain_sel() const { return gain_; }
  uint8_t res() const { return res_; }
  uint32_t transactions_last_step() const { return txns_; }
  uint32_t not_ready() const { return not_ready_; }  // RM answered "not ready"
  uint32_t errors() const { return errors_; }        // ERROR / malformed answers seen

 private:
  bool txn(I2cBus& bus, const uint8_t* tx, uint8_t tx_len, uint8_t* rx, uint8_t rx_len);
  void fail(uint32_t bit);
  void restart_after_reset();
  bool count_error();  // true when the error limit is reached (fault raised)
  bool write_reg(I2cBus& bus, uint8_t reg, uint16_t value);
  bool read_reg(I2cBus& bus, uint8_t reg, uint16_t* value);
  bool start_measurement(I2cBus& bus);
  void restart_measurement(I2cBus& bus);
  bool read_measurement(I2cBus& bus, FieldSample* out, bool* got);
  void do_init_step(I2cBus& bus);
  void do_stream_step(I2cBus& bus, FieldSample* out, bool* got);
  uint16_t conf0() const;
  uint16_t conf2() const;
  static uint32_t compute_period_ticks(const SensorConfig& cfg);

  SensorConfig cfg_;
  uint16_t stale_limit_ms_;
  uint8_t gain_;
  uint8_t res_;
  uint32_t period_ticks_;
  uint32_t half_axis_us_;
  uint32_t xy_time_us_;
  State state_;
  uint32_t faults_;

  uint64_t now_us_;    // this step's time
  uint32_t step_ns_;   // modelled bus time used so far in this step
  uint32_t txns_;      // transactions in this step
  uint64_t reset_ns_;  // when RT was sent
  uint64_t fault_us_;  // when the last fault was raised

  bool sm_outstanding_;
  uint64_t t_sample_us_;  // timestamp of the outstanding SM's sample
  uint64_t conv_end_ns_;  // its data-ready time
  uint8_t errors_in_row_;
  uint8_t init_restarts_;  // RS seen during the initialisation, in a row

  bool age_armed_;
  uint64_t age_ref_us_;  // last fresh sample (or stream start)
  bool have_last_raw_;
  int16_t last_raw_x_;
  int16_t last_raw_y_;
  uint16_t probe_value_;

  uint32_t samples_;
  uint32_t reinits_;
  uint32_t not_ready_;
  uint32_t errors_;
};

}  // namespace meeso

#endif  // MEESO_CORE_MLX90393_DRIVER_H
