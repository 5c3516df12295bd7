// Register-level MLX90393 emulator, an I2C target on the emulated bus.
//
// What it models (docs/reference/mlx90393.md; tags A2-A7 = its §2-§7):
// the command set (NOP, SB, SWOC, SM, RM, RR, WR, EX, HR, HS, RT; unknown
// commands are ACKed and answered with ERROR), the status byte (mode bits,
// ERROR, RS once after a reset, D1:D0 = data byte count), 32 RAM registers
// loaded from an NV image at power-up / RT / HR, single measurements with the
// datasheet conversion timing (each axis sampled at the middle of its own
// conversion window, in the chip's T, X, Y, Z order), burst mode (back-to-back
// conversions or BURST_DATA_RATE x 20 ms, whichever is longer; each repeat is
// assumed to take a full SM time, the cautious reading of A7), quantisation by
// GAIN_SEL/RES with clipping and the RES 2/3 unsigned offsets, a temperature
// word, and seeded Gaussian noise from its own integer PRNG (no <random>, whose
// output differs between standard libraries; no libm, so results are
// bit-identical on x86-64 and the Cortex-M3).
//
// Not modelled: WOC conversions (SWOC only sets the mode bit), TCMP_EN, the
// offset registers, SED, the TRG/INT pins, "first SM status must be read".
//
// C++11, no heap: the QEMU scenario runner links it too.
#ifndef MEESO_NATIVE_MLX90393_EMUL_H
#define MEESO_NATIVE_MLX90393_EMUL_H

#include <stdint.h>

#include "i2c_emul_bus.h"
#include "mlx90393_regs.h"

namespace meeso {

// Same values as enum meeso_native_fault (meeso_native.h).
enum class EmulFault : uint8_t {
  kNak = 1,          // bus level: every transaction NAKed
  kStuckBus = 2,     // bus level: every transaction times out
  kStale = 3,        // acks, but every conversion returns the same words
  kWrongId = 4,      // another device: writes ignored, reads return garbage
  kSensorReset = 5,  // one shot: power glitch, registers from NV, idle, RS set
  kUnplug = 6,       // NAK while active; a fresh power-up when cleared
};

// Exact continuous field for tests: the true field in the sensor frame.
class FieldSource {
 public:
  virtual void field_at(uint64_t t_us, float* b3) = 0;

 protected:
  ~FieldSource() {}
};

class Mlx90393Emul : public I2cTarget {
 public:
  static const uint8_t kHistory = 16;  // set_field_ut() ring length
  static const uint8_t kDefaultAddress = 0x0C;

  explicit Mlx90393Emul(uint64_t seed = 1);

  // Power-on: RAM from NV, idle, no data, RS reported in the next response.
  void power_up();

  // Field input (1): samples of the true field; the emulator interpolates
  // linearly between them and holds the first/last value outside the ring.
  void set_field_ut(uint64_t t_us, float bx_ut, float by_ut, float bz_ut);
  // Field input (2): a continuous source; overrides (1) while non-null.
  void set_field_source(FieldSource* source) { source_ = source; }

  void set_noise_ut(float rms_ut);  // RMS per axis; 0 = noiseless; negative/NaN -> 0
  float noise_ut() const { return noise_rms_ut_; }
  void reseed(uint64_t seed);
  void set_temperature_c(float temp_c) { temp_c_ = temp_c; }

  // Sensor-side faults (kStale, kWrongId, kSensorReset, kUnplug). kNak and
  // kStuckBus live on the bus: use apply_native_fault() to route any fault.
  void set_fault(EmulFault fault, bool active);
  bool powered() const { return powered_; }
  bool stale() const { return stale_; }
  bool wrong_id() const { return wrong_id_; }

  // Test access to the RAM and NV images.
  uint16_t reg(uint8_t r) const { return r < mlx::kRegCount ? regs_[r] : 0; }
  void set_nv(uint8_t r, uint16_t v) {
    if (r < mlx::kRegCount) nv_[r] = v;
  }

  // Counters for tests.
  uint32_t commands() const { return commands_; }
  uint32_t command_count(uint8_t opcode) const { return by_opcode_[(opcode >> 4) & 0xF]; }
  uint32_t conversions() const { return conversions_; }
  uint32_t errors() const { return errors_; }          // responses with ERROR set
  uint32_t not_ready() const { return not_ready_; }    // RM before the conversion finished
  uint32_t double_reads() const { return double_reads_; }  // RM of data already read
  uint32_t resets() const { return resets_; }          // power-ups, glitches and RT
  uint8_t last_status() const { return resp_len_ > 0 ? resp_[0] : 0; }

  bool on_write(const uint8_t* tx, uint8_t tx_len, uint64_t t_ns) override;
  bool on_read(uint8_t* rx, uint8_t rx_len, uint64_t t_ns) override;

 private:
  enum class Mode : uint8_t { kIdle, kBurst, kWoc };
  struct Conversion {
    uint64_t t_cmd_ns;  // when the conversion's command (or burst slot) started
    uint8_t zyxt;
    uint8_t gain;
    uint8_t osr;
    uint8_t dig_filt;
    uint8_t osr2;
    uint8_t res[3];  // X, Y, Z
  };
  struct FieldPoint {
    uint64_t t_us;
    float b[3];
  };

  void reset_state();
  Conversion capture(uint64_t t_cmd_ns, uint8_t zyxt) const;
  uint64_t conversion_ns(const Conversion& c) const;
  uint64_t burst_period_ns() const;
  void compute_words(const Conversion& c, uint16_t* words);  // T, X, Y, Z
  void field_at_ns(uint64_t t_ns, float* b3);
  float gaussian();
  uint64_t next_random();
  uint8_t status_bits(uint64_t t_ns) const;
  void respond(uint8_t status, const uint16_t* words, uint8_t n_words);

  void cmd_sm(uint8_t zyxt, uint64_t t_ns, uint8_t* status);
  void cmd_sb(uint8_t zyxt, uint64_t t_ns, uint8_t* status);
  void cmd_rm(uint8_t zyxt, uint64_t t_ns);
  void garbage_response(const uint8_t* tx, uint8_t tx_len);

  uint16_t regs_[mlx::kRegCount];
  uint16_t nv_[mlx::kRegCount];
  Mode mode_;
  bool sm_active_;
  Conversion conv_;
  bool conv_read_;
  uint64_t burst_t0_ns_;
  uint64_t burst_last_read_;  // index + 1 of the last burst conversion read; 0 = none
  bool rs_pending_;
  bool powered_;
  bool stale_;
  bool wrong_id_;
  bool have_frozen_;
  uint16_t frozen_[4];

  uint8_t resp_[1 + 8];
  uint8_t resp_len_;

  FieldSource* source_;
  FieldPoint ring_[kHistory];
  uint8_t ring_count_;
  uint8_t ring_head_;  // index of the oldest entry

  float noise_rms_ut_;
  float temp_c_;
  uint64_t rng_;

  uint32_t commands_;
  uint32_t by_opcode_[16];
  uint32_t conversions_;
  uint32_t errors_;
  uint32_t not_ready_;
  uint32_t double_reads_;
  uint32_t resets_;
};

// Routes a meeso_native_fault value to where it acts: NAK and stuck bus on the
// bus, the rest on the emulator. Unknown values are ignored (returns false).
bool apply_native_fault(I2cEmulBus& bus, Mlx90393Emul& emul, int fault, bool active);

}  // namespace meeso

#endif  // MEESO_NATIVE_MLX90393_EMUL_H
