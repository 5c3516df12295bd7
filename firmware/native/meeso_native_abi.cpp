// C ABI of the native firmware (meeso_native.h) over one VirtualDue. This is
// the host-side shell, so create() may use the heap; everything inside the
// VirtualDue is fixed-size.
#include "meeso_native.h"

#include <new>

#include "virtual_due.h"

#define MEESO_API extern "C" __attribute__((visibility("default")))

struct meeso_native {
  explicit meeso_native(uint64_t seed) : due(seed) {}
  meeso::VirtualDue due;
};

MEESO_API uint32_t meeso_native_abi_version(void) { return MEESO_NATIVE_ABI_VERSION; }

MEESO_API meeso_native* meeso_native_create(uint64_t seed) {
  return new (std::nothrow) meeso_native(seed);
}

MEESO_API void meeso_native_destroy(meeso_native* fw) { delete fw; }

MEESO_API void meeso_native_reset(meeso_native* fw) {
  if (fw) fw->due.reset();
}

MEESO_API void meeso_native_set_field_ut(meeso_native* fw, float bx_ut, float by_ut, float bz_ut) {
  if (fw) fw->due.set_field_ut(bx_ut, by_ut, bz_ut);
}

MEESO_API void meeso_native_set_noise_ut(meeso_native* fw, float rms_ut) {
  if (fw) fw->due.sensor().set_noise_ut(rms_ut);
}

MEESO_API void meeso_native_step(meeso_native* fw, uint32_t n) {
  if (fw) fw->due.step(n);
}

MEESO_API void meeso_native_service(meeso_native* fw) {
  if (fw) fw->due.service();
}

MEESO_API void meeso_native_run(meeso_native* fw, uint32_t n, const float* field_ut,
                                uint16_t* dac_code_out, float* v_cmd_out) {
  if (!fw) return;
  for (uint32_t i = 0; i < n; ++i) {
    if (field_ut) fw->due.set_field_ut(field_ut[3 * i], field_ut[3 * i + 1], field_ut[3 * i + 2]);
    fw->due.step();
    if (dac_code_out) dac_code_out[i] = fw->due.dac_code();
    if (v_cmd_out) v_cmd_out[i] = fw->due.fw().v_cmd_v();
  }
}

MEESO_API uint16_t meeso_native_dac_code(const meeso_native* fw) { return fw ? fw->due.dac_code() : 0; }

MEESO_API float meeso_native_v_cmd(const meeso_native* fw) { return fw ? fw->due.fw().v_cmd_v() : 0.0f; }

MEESO_API float meeso_native_ipmc_volts(const meeso_native* fw) {
  return fw ? fw->due.ipmc_volts() : 0.0f;
}

MEESO_API float meeso_native_v_out(const meeso_native* fw) { return fw ? fw->due.v_out() : 0.0f; }

MEESO_API size_t meeso_native_rx_write(meeso_native* fw, const uint8_t* data, size_t n) {
  if (!fw || !data) return 0;
  return fw->due.rx_write(data, n);
}

MEESO_API size_t meeso_native_rx_space(const meeso_native* fw) { return fw ? fw->due.rx_space() : 0; }

MEESO_API size_t meeso_native_tx_read(meeso_native* fw, uint8_t* buf, size_t cap) {
  if (!fw || !buf) return 0;
  return fw->due.tx_read(buf, cap);
}

MEESO_API void meeso_native_set_link(meeso_native* fw, uint32_t bytes_per_tick, int host_reading) {
  if (fw) fw->due.board().set_link(bytes_per_tick, host_reading != 0);
}

MEESO_API void meeso_native_inject_fault(meeso_native* fw, int fault, int active) {
  if (!fw) return;
  // The output chain's faults act on the read-back model, the rest on the sensor and bus.
  if (fw->due.board().loopback().set_fault(fault, active != 0)) return;
  meeso::apply_native_fault(fw->due.bus(), fw->due.sensor(), fault, active != 0);
}

MEESO_API void meeso_native_get_state(const meeso_native* fw, meeso_native_state* out) {
  if (!fw || !out) return;
  const meeso::Firmware& f = fw->due.fw();
  out->tick = f.ticks();
  out->t_us = fw->due.now_us();
  out->theta_rad = f.theta_rad();
  out->freq_hz = f.freq_hz();
  out->lock = static_cast<int32_t>(f.lock());
  out->mode = static_cast<int32_t>(f.config().mode);
  out->faults_active = f.faults_active();
  out->faults_latched = f.faults_latched();
  out->overruns = f.overruns();
  out->tele_drops = f.tele_drops();
  out->rx_drops = f.rx_drops();
  out->sensor_samples = f.samples();
  out->v_cmd_v = f.v_cmd_v();
  out->dac_code = fw->due.dac_code();
  out->bx_ut = f.bx_ut();
  out->by_ut = f.by_ut();
  out->amp_enabled = fw->due.amp_enabled() ? 1 : 0;
}
