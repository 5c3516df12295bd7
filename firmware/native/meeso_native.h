/* C ABI of the native firmware build (libmeeso_native.so).
 *
 * One instance = one virtual Arduino Due running the unmodified portable core,
 * with a simulated clock (1 ms ticks), an MLX90393 register-level emulator on
 * an emulated I2C bus, and a byte pipe standing in for the USB serial link.
 * Python (sim/, host/, hil_tests/) drives it through ctypes. Deterministic:
 * the same seed and the same calls give the same bytes and DAC codes.
 */
#ifndef MEESO_NATIVE_H
#define MEESO_NATIVE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct meeso_native meeso_native;

/* The ABI version, the fault codes and the state struct come from the contract. */
/* BEGIN GENERATED native_abi */
/* GENERATED from firmware/contract/contract.toml by firmware/contract/generate.py: do not edit; run `make generate`. */
#define MEESO_NATIVE_ABI_VERSION 2u

/* Faults the emulated sensor and bus can be told to show. */
enum meeso_native_fault {
  MEESO_FAULT_NAK = 1, /* sensor stops acknowledging its address */
  MEESO_FAULT_STUCK_BUS = 2, /* SDA held low: every transaction times out */
  MEESO_FAULT_STALE = 3, /* sensor acks but its data stop updating */
  MEESO_FAULT_WRONG_ID = 4, /* a different device answers at the address */
  MEESO_FAULT_SENSOR_RESET = 5, /* one-shot: the sensor resets itself (power glitch) */
  MEESO_FAULT_UNPLUG = 6, /* sensor gone: NAK and registers lost; on clear it powers up fresh */
  MEESO_FAULT_LOOP_OPEN = 7, /* read-back wire open at the amplifier: the divider node sits at its bias (reads 0 V) */
  MEESO_FAULT_AMP_GAIN = 8, /* amplifier gain 10 % above nominal */
  MEESO_FAULT_AMP_OFFSET = 9 /* amplifier output offset +0.15 V */
};

typedef struct {
  uint32_t tick; /* ticks since boot */
  uint64_t t_us; /* simulated time */
  float theta_rad; /* tracker's magnet angle at the next DAC edge */
  float freq_hz; /* tracker's frequency estimate (signed) */
  int32_t lock; /* lock state (0 none, 1 acquiring, 2 locked) */
  int32_t mode; /* mode (0 off, 1 dc, 2 sine, 3 square, 4 delay) */
  uint32_t faults_active; /* active fault bits */
  uint32_t faults_latched; /* sticky until the `clear` command */
  uint32_t overruns; /* tick overruns */
  uint32_t tele_drops; /* telemetry frames dropped because the link was full */
  uint32_t rx_drops; /* host bytes lost because the RX buffer was full */
  uint32_t sensor_samples; /* fresh samples delivered by the driver */
  float v_cmd_v; /* commanded volts for the next edge */
  uint16_t dac_code; /* code on DAC0 since the last edge */
  float bx_ut; /* latest sensor reading, X */
  float by_ut; /* latest sensor reading, Y */
  int32_t amp_enabled; /* the amplifier-enable line as the board last drove it: 1 on, 0 off */
} meeso_native_state;
/* END GENERATED native_abi */

uint32_t meeso_native_abi_version(void);

/* seed drives the emulator's noise; boot ids derive from it too. */
meeso_native* meeso_native_create(uint64_t seed);
void meeso_native_destroy(meeso_native* fw);

/* A device reset (as the reset button): firmware state back to boot, a new
 * boot id, pending bytes lost; the sensor keeps its power. */
void meeso_native_reset(meeso_native* fw);

/* The true field at the sensor, in the sensor's X/Y/Z frame, at the END of the
 * coming tick (the simulated time the next step advances to): call it, then
 * step. The emulator interpolates linearly between successive calls to
 * evaluate the field at the middle of each axis's conversion window. */
void meeso_native_set_field_ut(meeso_native* fw, float bx_ut, float by_ut, float bz_ut);

/* Sensor noise, RMS per axis in uT (default: the datasheet-typical value for
 * the chosen gain). */
void meeso_native_set_noise_ut(meeso_native* fw, float rms_ut);

/* Advance n ticks; each tick = DAC edge, tick(), service(). */
void meeso_native_step(meeso_native* fw, uint32_t n);

/* Run only the background service (command handling, telemetry formatting)
 * without advancing time: lets a real-time bench answer commands at once. */
void meeso_native_service(meeso_native* fw);

/* Batch: for i in [0, n): set field (field_ut[3i..3i+2]), step one tick, and
 * record the DAC code written at that tick's edge and the commanded volts.
 * Either output pointer may be NULL. */
void meeso_native_run(meeso_native* fw, uint32_t n, const float* field_ut, uint16_t* dac_code_out,
                      float* v_cmd_out);

uint16_t meeso_native_dac_code(const meeso_native* fw);
float meeso_native_v_cmd(const meeso_native* fw);
/* Volts the firmware's output calibration says dac_code produces. */
float meeso_native_v_out(const meeso_native* fw);
/* Volts the model of the output chain (DAC0 -> amplifier stage -> relay)
 * puts on the IPMC terminals for that code, with the amplifier faults
 * (MEESO_FAULT_AMP_GAIN, MEESO_FAULT_AMP_OFFSET) applied: what the output
 * read-back measures, before its divider and ADC. */
float meeso_native_ipmc_volts(const meeso_native* fw);

/* Host -> device bytes; returns how many the device's RX buffer accepted.
 * Every byte is offered: one that does not fit is lost and counted in
 * rx_drops, as a UART byte arriving at a full buffer. */
size_t meeso_native_rx_write(meeso_native* fw, const uint8_t* data, size_t n);
/* Bytes the device's RX buffer takes now. The native USB port is flow
 * controlled (the host's writes wait), so a host modelling it writes no more
 * than this and nothing is dropped. */
size_t meeso_native_rx_space(const meeso_native* fw);
/* Device -> host bytes; returns how many were copied. */
size_t meeso_native_tx_read(meeso_native* fw, uint8_t* buf, size_t cap);
/* Link model: bytes per tick the virtual USB link can carry (0 = unlimited,
 * the default). With the host not reading (attached = 0) the link fills and
 * telemetry is dropped and counted, as on a Due whose host went away. */
void meeso_native_set_link(meeso_native* fw, uint32_t bytes_per_tick, int host_reading);

/* Sensor and bus faults (1-6), and the output chain's (7-9: open read-back
 * wire, amplifier gain +10 %, output offset +0.15 V), which change only what
 * the read-back measures. */
void meeso_native_inject_fault(meeso_native* fw, int fault, int active);

void meeso_native_get_state(const meeso_native* fw, meeso_native_state* out);

#ifdef __cplusplus
}
#endif

#endif /* MEESO_NATIVE_H */
