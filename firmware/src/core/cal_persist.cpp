#include "cal_persist.h"

#include <string.h>

#include "params.h"

namespace meeso {

namespace {

bool is_stored_param(const char* name) {
  return strncmp(name, "cal.", 4) == 0 || strncmp(name, "out.cal_", 8) == 0;
}

bool same_record(const StoredCal& a, const StoredCal& b) {
  uint8_t pa[FlashPages::kPageBytes];
  uint8_t pb[FlashPages::kPageBytes];
  CalStore::encode(a, 0, pa);
  CalStore::encode(b, 0, pb);
  return memcmp(pa, pb, CalStore::kRecordBytes) == 0;
}

}  // namespace

StoredCal stored_from_config(const Config& cfg) {
  StoredCal c;
  c.cal = cfg.cal;
  c.cal_code_a = cfg.out.cal_code_a;
  c.cal_volts_a = cfg.out.cal_volts_a;
  c.cal_code_b = cfg.out.cal_code_b;
  c.cal_volts_b = cfg.out.cal_volts_b;
  return c;
}

bool apply_stored(const StoredCal& c, Config* cfg) {
  Config cand = *cfg;
  cand.cal = c.cal;
  cand.out.cal_code_a = c.cal_code_a;
  cand.out.cal_volts_a = c.cal_volts_a;
  cand.out.cal_code_b = c.cal_code_b;
  cand.out.cal_volts_b = c.cal_volts_b;
  for (size_t i = 0; i < param_count(); ++i) {
    const ParamDesc& d = *param_at(i);
    if (!is_stored_param(d.name)) continue;
    const float v = param_get_float(cand, d);
    if (!(v >= d.min && v <= d.max)) return false;
  }
  if (config_check(cand) != ConfigIssue::kNone) return false;
  *cfg = cand;
  return true;
}

CalState cal_boot(FlashPages* flash, Config* cfg) {
  CalState s = {CalSource::kDefaults, 0};
  if (flash == 0) return s;
  StoredCal c;
  uint32_t seq = 0;
  int8_t slot = -1;
  if (CalStore::load(*flash, &c, &seq, &slot) != CalStore::Load::kLoaded) return s;
  if (!apply_stored(c, cfg)) return s;
  s.source = CalSource::kFlash;
  s.seq = seq;
  return s;
}

CalSaveResult cal_save(FlashPages* flash, const Config& cfg, CalState* state) {
  if (flash == 0) return CalSaveResult::kNoFlash;
  const StoredCal want = stored_from_config(cfg);
  if (!CalStore::save(*flash, want)) return CalSaveResult::kFlashError;
  // Read back what a boot would load: it must be this calibration.
  StoredCal got;
  uint32_t seq = 0;
  int8_t slot = -1;
  if (CalStore::load(*flash, &got, &seq, &slot) != CalStore::Load::kLoaded || !same_record(want, got)) {
    return CalSaveResult::kFlashError;
  }
  state->source = CalSource::kFlash;
  state->seq = seq;
  return CalSaveResult::kOk;
}

}  // namespace meeso
