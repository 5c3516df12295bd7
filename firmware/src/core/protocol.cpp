#include "protocol.h"

#include <string.h>

#include "crc16.h"
#include "version.h"

namespace meeso {
namespace {

struct Token {
  const char* p;
  size_t n;
};

static const size_t kMaxTokens = 16;

bool token_is(const Token& t, const char* s) {
  const size_t n = strlen(s);
  return t.n == n && memcmp(t.p, s, n) == 0;
}

bool is_id_char(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

size_t tokenize(const char* s, size_t len, Token* out, size_t max, bool* too_many) {
  size_t n = 0;
  size_t i = 0;
  *too_many = false;
  while (i < len) {
    while (i < len && s[i] == ' ') ++i;
    if (i >= len) break;
    const size_t start = i;
    while (i < len && s[i] != ' ') ++i;
    if (n == max) {
      *too_many = true;
      return n;
    }
    out[n].p = s + start;
    out[n].n = i - start;
    ++n;
  }
  return n;
}

const char* const kLockNames[] = {
#define MEESO_X(id, name) name,
    MEESO_LOCK_STATES(MEESO_X)
#undef MEESO_X
};

const char* lock_name(uint8_t lock) { return lock < kLockStateCount ? kLockNames[lock] : kLockNames[0]; }

// Builds one reply. Every path ends in ok() or err() exactly once.
class Reply {
 public:
  Reply(TextWriter& w, const char* id) : w_(w), id_(id) {}
  TextWriter& ok(const char* cmd) {
    prefix();
    w_.put("ok ");
    w_.put(cmd);
    return w_;
  }
  TextWriter& err(ErrorCode code) {
    w_.truncate(0);
    prefix();
    w_.put("err ");
    w_.put_u32(static_cast<uint32_t>(code));
    w_.put(' ');
    w_.put(error_name(code));
    w_.put(' ');
    return w_;
  }
  const char* id() const { return id_; }

 private:
  void prefix() {
    if (id_[0]) {
      w_.put('@');
      w_.put(id_);
      w_.put(' ');
    }
  }
  TextWriter& w_;
  const char* id_;
};

ParamLimits limits_for(const CommandTarget& t) {
  ParamLimits lim;
  lim.max_tele_rate_hz = tele_rate_cap_hz(t.link_bytes_per_s());
  return lim;
}

// One "name=value" item of a reply.
void put_param(TextWriter& w, const Config& cfg, const ParamDesc& d, const char* shown_name) {
  w.put(' ');
  w.put(shown_name);
  w.put('=');
  param_format_value(cfg, d, w);
}

void put_named(TextWriter& w, const Config& cfg, const char* full_name, const char* shown_name) {
  const int i = param_find(full_name, strlen(full_name));
  if (i >= 0) put_param(w, cfg, *param_at(static_cast<size_t>(i)), shown_name);
}

static const char kOutcalUsage[] = "outcal <code_a> <volts_a> <code_b> <volts_b>";

bool is_output_cal(const ParamDesc& d) { return strncmp(d.name, "out.cal_", 8) == 0; }

// Applies "name value" to cand; on failure writes the error and returns false.
// owner: the command owns the (read-only to `set`) parameter, as outcal owns out.cal_*.
bool apply_param(Reply& r, Config* cand, const char* name, size_t name_len, const char* val,
                 size_t val_len, const ParamLimits& lim, bool owner = false) {
  const int idx = param_find(name, name_len);
  if (idx < 0) {
    r.err(ErrorCode::kUnknown).put(name, name_len);
    return false;
  }
  const ParamDesc& d = *param_at(static_cast<size_t>(idx));
  const ErrorCode e = owner ? param_write_text(cand, d, val, val_len, lim)
                            : param_set_text(cand, d, val, val_len, lim);
  if (e == ErrorCode::kOk) return true;
  TextWriter& w = r.err(e);
  w.put(d.name);
  w.put('=');
  w.put(val, val_len > 24 ? 24 : val_len);
  switch (e) {
    case ErrorCode::kRange:
      w.put(" allowed ");
      param_format_allowed(d, w);
      break;
    case ErrorCode::kArg:
      w.put(d.type == ParamType::kFloat ? " not a number" : " not an integer");
      break;
    case ErrorCode::kReadonly:
      w.put(" is read-only");
      if (is_output_cal(d)) {
        w.put("; write all four points at once: ");
        w.put(kOutcalUsage);
      } else if (strcmp(d.name, "term.echo") == 0) {
        w.put("; a person at a terminal types `echo on` or `echo off`");
      }
      break;
    default:
      break;
  }
  return false;
}

// Cross-field rules on the whole candidate; on failure writes the error.
bool check_candidate(Reply& r, const Config& cand) {
  switch (config_check(cand)) {
    case ConfigIssue::kNone:
      return true;
    case ConfigIssue::kSensorConfig: {
      TextWriter& w = r.err(ErrorCode::kRange);
      w.put("sensor.osr=");
      w.put_u32(cand.sensor.osr);
      w.put(" sensor.dig_filt=");
      w.put_u32(cand.sensor.dig_filt);
      w.put(" sensor.range_ut=");
      w.put_float(cand.sensor.range_ut);
      w.put(" rejected: (osr,dig_filt) (0,0) (0,1) (1,0) are illegal");
      return false;
    }
    case ConfigIssue::kOutputCal: {
      TextWriter& w = r.err(ErrorCode::kRange);
      w.put("out.cal_code_a=");
      w.put_u32(cand.out.cal_code_a);
      w.put(" out.cal_volts_a=");
      w.put_float(cand.out.cal_volts_a);
      w.put(" out.cal_code_b=");
      w.put_u32(cand.out.cal_code_b);
      w.put(" out.cal_volts_b=");
      w.put_float(cand.out.cal_volts_b);
      w.put(" rejected: codes must differ, |slope| within [0.1,100] mV/code, 0 V reachable");
      return false;
    }
  }
  return true;
}

bool refuse_if_busy(Reply& r, CommandTarget& t) {
  if (!t.change_pending()) return false;
  r.err(ErrorCode::kBusy).put("previous change not applied yet, retry");
  return true;
}

struct ModeSpec {
  const char* command;
  Mode mode;
  const char* prefix;  // parameter prefix of its keys ("sine."), "" when it takes none
  const char* shown;   // keys listed in the reply, separated by spaces
};

const ModeSpec kModes[] = {
#define MEESO_X(id, name, prefix, keys) {name, Mode::id, prefix, keys},
    MEESO_MODES(MEESO_X)
#undef MEESO_X
};

// The next space-separated word of a key list at *p (advanced past it); false at the end.
bool next_key(const char** p, const char** key, size_t* len) {
  const char* s = *p;
  while (*s == ' ') ++s;
  if (*s == '\0') return false;
  const char* e = s;
  while (*e != '\0' && *e != ' ') ++e;
  *key = s;
  *len = static_cast<size_t>(e - s);
  *p = e;
  return true;
}

void cmd_mode(Reply& r, CommandTarget& t, const ModeSpec& m, const Token* tok, size_t n) {
  if (refuse_if_busy(r, t)) return;
  Config cand = t.accepted_config();
  const ParamLimits lim = limits_for(t);
  char name[40];
  const size_t plen = strlen(m.prefix);
  for (size_t i = 1; i < n; ++i) {
    const char* eq = static_cast<const char*>(memchr(tok[i].p, '=', tok[i].n));
    const char* key = tok[i].p;
    size_t key_len = 0;
    const char* val;
    size_t val_len;
    if (eq) {
      key_len = static_cast<size_t>(eq - key);
      val = eq + 1;
      val_len = tok[i].n - key_len - 1;
    } else if (m.mode == Mode::kDc && n == 2) {
      const char* keys = m.shown;
      next_key(&keys, &key, &key_len);  // `dc 2.5`: the one positional form, for dc's one key
      val = tok[i].p;
      val_len = tok[i].n;
    } else {
      TextWriter& w = r.err(ErrorCode::kArg);
      w.put("expected key=value, got ");
      w.put(tok[i].p, tok[i].n > 24 ? 24 : tok[i].n);
      return;
    }
    if (plen == 0 || plen + key_len >= sizeof name || key_len == 0) {
      r.err(ErrorCode::kUnknown).put(key, key_len > 24 ? 24 : key_len);
      return;
    }
    memcpy(name, m.prefix, plen);
    memcpy(name + plen, key, key_len);
    if (!apply_param(r, &cand, name, plen + key_len, val, val_len, lim)) return;
  }
  cand.mode = m.mode;
  if (!check_candidate(r, cand)) return;
  t.post_change(cand, false);
  TextWriter& w = r.ok(m.command);
  const char* keys = m.shown;
  const char* key;
  size_t klen;
  while (next_key(&keys, &key, &klen)) {
    memcpy(name, m.prefix, plen);
    memcpy(name + plen, key, klen);
    name[plen + klen] = '\0';
    put_named(w, cand, name, name + plen);
  }
}

// `echo on|off`: `set term.echo 1|0` in words a person types at a terminal.
void cmd_echo(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  if (n != 2 || !(token_is(tok[1], "on") || token_is(tok[1], "off"))) {
    r.err(ErrorCode::kArg).put("usage: echo on|off");
    return;
  }
  if (refuse_if_busy(r, t)) return;
  Config cand = t.accepted_config();
  cand.term.echo = token_is(tok[1], "on") ? 1u : 0u;
  t.post_change(cand, false);
  TextWriter& w = r.ok("echo");
  w.put(cand.term.echo ? " on" : " off");
}

void cmd_set(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  if (n != 3) {
    r.err(ErrorCode::kArg).put("usage: set <name> <value>");
    return;
  }
  if (param_find(tok[1].p, tok[1].n) < 0) {
    r.err(ErrorCode::kUnknown).put(tok[1].p, tok[1].n > 40 ? 40 : tok[1].n);
    return;
  }
  if (refuse_if_busy(r, t)) return;
  Config cand = t.accepted_config();
  if (!apply_param(r, &cand, tok[1].p, tok[1].n, tok[2].p, tok[2].n, limits_for(t))) return;
  if (!check_candidate(r, cand)) return;
  t.post_change(cand, false);
  const ParamDesc& d = *param_at(static_cast<size_t>(param_find(tok[1].p, tok[1].n)));
  put_param(r.ok("set"), cand, d, d.name);
}

// All four output-calibration values in one change: the tick never runs on a
// half-written calibration (whose 0 V code could be volts on a real stage).
void cmd_outcal(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  if (n != 5) {
    TextWriter& w = r.err(ErrorCode::kArg);
    w.put("usage: ");
    w.put(kOutcalUsage);
    return;
  }
  if (refuse_if_busy(r, t)) return;
  static const char* const kNames[] = {"out.cal_code_a", "out.cal_volts_a", "out.cal_code_b",
                                       "out.cal_volts_b"};
  Config cand = t.accepted_config();
  const ParamLimits lim = limits_for(t);
  for (size_t i = 0; i < 4; ++i) {
    if (!apply_param(r, &cand, kNames[i], strlen(kNames[i]), tok[i + 1].p, tok[i + 1].n, lim, true)) {
      return;
    }
  }
  if (!check_candidate(r, cand)) return;
  t.post_change(cand, false);
  TextWriter& w = r.ok("outcal");
  for (size_t i = 0; i < 4; ++i) put_named(w, cand, kNames[i], kNames[i] + 4);  // "cal_code_a"
}

// `save`: the calibration (cal.*, out.cal_*) into the board's flash, only
// while the output is OFF (docs/calibration.md). The page write blocks this
// service() call for a few milliseconds, never the tick.
void cmd_save(Reply& r, CommandTarget& t) {
  if (refuse_if_busy(r, t)) return;
  const Config& cfg = t.accepted_config();
  if (cfg.mode != Mode::kOff) {
    TextWriter& w = r.err(ErrorCode::kSave);
    w.put("mode=");
    param_format_value(cfg, *param_at(static_cast<size_t>(param_find("mode", 4))), w);
    w.put(": save only while off (send off first); flash unchanged");
    return;
  }
  switch (t.save_cal()) {
    case CalSaveResult::kOk: {
      TextWriter& w = r.ok("save");
      w.put(" cal_seq=");
      w.put_u32(t.cal_state().seq);
      return;
    }
    case CalSaveResult::kNoFlash:
      r.err(ErrorCode::kSave).put("this board has no calibration flash");
      return;
    case CalSaveResult::kFlashError:
      r.err(ErrorCode::kSave).put("flash write failed; a boot still loads the previous calibration");
      return;
  }
}

void cmd_get(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  if (n != 2) {
    r.err(ErrorCode::kArg).put("usage: get <name>");
    return;
  }
  const int i = param_find(tok[1].p, tok[1].n);
  if (i < 0) {
    r.err(ErrorCode::kUnknown).put(tok[1].p, tok[1].n > 40 ? 40 : tok[1].n);
    return;
  }
  const ParamDesc& d = *param_at(static_cast<size_t>(i));
  put_param(r.ok("get"), t.accepted_config(), d, d.name);
}

void cmd_param(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  int32_t idx;
  if (n != 2 || !parse_int(tok[1].p, tok[1].n, &idx)) {
    r.err(ErrorCode::kArg).put("usage: param <index>");
    return;
  }
  if (idx < 0 || static_cast<size_t>(idx) >= param_count()) {
    TextWriter& w = r.err(ErrorCode::kRange);
    w.put("index=");
    w.put(tok[1].p, tok[1].n > 12 ? 12 : tok[1].n);
    w.put(" allowed [0,");
    w.put_u32(static_cast<uint32_t>(param_count() - 1));
    w.put(']');
    return;
  }
  const ParamDesc& d = *param_at(static_cast<size_t>(idx));
  TextWriter& w = r.ok("param");
  w.put(" index=");
  w.put_i32(idx);
  w.put(" name=");
  w.put(d.name);
  w.put(" type=");
  w.put(param_type_char(d.type));
  w.put(" unit=");
  w.put(d.unit);
  w.put(" min=");
  param_format_min(d, w);
  w.put(" max=");
  param_format_max(d, w);
  w.put(" value=");
  param_format_value(t.accepted_config(), d, w);
  // Since protocol 1 was first released, appended (older hosts ignore keys they
  // do not know): the default, read-only, and the meaning, which runs to the
  // end of the line (docs/protocol.md).
  w.put(" default=");
  param_format_default(d, w);
  w.put(" ro=");
  w.put(d.readonly ? '1' : '0');
  w.put(" meaning=");
  w.put(d.meaning);
}

void cmd_stream(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  if (n != 2) {
    r.err(ErrorCode::kArg).put("usage: stream <rate_hz>");
    return;
  }
  if (refuse_if_busy(r, t)) return;
  Config cand = t.accepted_config();
  static const char kName[] = "tele.rate_hz";
  if (!apply_param(r, &cand, kName, sizeof kName - 1, tok[1].p, tok[1].n, limits_for(t))) return;
  t.post_change(cand, false);
  TextWriter& w = r.ok("stream");
  w.put(" rate_hz=");
  w.put_u32(tele_rate_for(cand.tele.decimation));
}

// ------------------------------------------------------------------ table --
// `table begin|put|commit|get ...` upload and read back the TABLE law's table
// (table_store.h); `table [phase_deg=..]` is the mode command.
static const size_t kTableGetMax = 16;  // points per `table get` reply

void put_table_head(TextWriter& w, const Table& tb) {
  w.put(" points=");
  w.put_u32(tb.points);
  w.put(" crc=");
  w.put_hex(tb.crc, 4);
}

bool table_busy(Reply& r, TableStore& ts) {
  if (!ts.switch_pending()) return false;
  r.err(ErrorCode::kBusy).put("previous table commit not applied yet, retry");
  return true;
}

void table_not_open(Reply& r) {
  r.err(ErrorCode::kTable).put("no upload open: table begin <points> first; table unchanged");
}

void cmd_table_begin(Reply& r, TableStore& ts, const Token* tok, size_t n) {
  int32_t p;
  if (n != 3 || !parse_int(tok[2].p, tok[2].n, &p)) {
    r.err(ErrorCode::kArg).put("usage: table begin <points>");
    return;
  }
  if (table_busy(r, ts)) return;
  if (ts.begin(p < 0 ? 0u : static_cast<uint32_t>(p)) != TableResult::kOk) {
    TextWriter& w = r.err(ErrorCode::kRange);
    w.put("points=");
    w.put_i32(p);
    w.put(" allowed [1,");
    w.put_u32(kTableMaxPoints);
    w.put(']');
    return;
  }
  TextWriter& w = r.ok("table begin");
  w.put(" points=");
  w.put_u32(ts.upload_points());
}

void cmd_table_put(Reply& r, TableStore& ts, const Token* tok, size_t n) {
  int32_t index;
  if (n < 4 || !parse_int(tok[2].p, tok[2].n, &index)) {
    r.err(ErrorCode::kArg).put("usage: table put <index> <mv> [<mv> ...]");
    return;
  }
  int32_t mv[kMaxTokens];
  const uint32_t count = static_cast<uint32_t>(n - 3);
  for (uint32_t k = 0; k < count; ++k) {
    if (!parse_int(tok[3 + k].p, tok[3 + k].n, &mv[k])) {
      TextWriter& w = r.err(ErrorCode::kArg);
      w.put(tok[3 + k].p, tok[3 + k].n > 12 ? 12 : tok[3 + k].n);
      w.put(" not an integer (millivolts)");
      return;
    }
  }
  if (table_busy(r, ts)) return;
  uint32_t bad = 0;
  const TableResult res =
      ts.put(index < 0 ? 0xffffffffu : static_cast<uint32_t>(index), mv, count, &bad);
  if (res == TableResult::kNotOpen) {
    table_not_open(r);
    return;
  }
  if (res == TableResult::kIndex) {
    TextWriter& w = r.err(ErrorCode::kRange);
    w.put("index=");
    w.put_i32(index);
    w.put(" count=");
    w.put_u32(count);
    w.put(" allowed points [0,");
    w.put_u32(ts.upload_points());
    w.put(')');
    return;
  }
  if (res == TableResult::kValue) {
    TextWriter& w = r.err(ErrorCode::kRange);
    w.put("table[");
    w.put_u32(bad);
    w.put("]=");
    w.put_i32(mv[bad - static_cast<uint32_t>(index)]);
    w.put(" allowed [-");
    w.put_u32(static_cast<uint32_t>(kTableLimitMv));
    w.put(',');
    w.put_u32(static_cast<uint32_t>(kTableLimitMv));
    w.put("] mV; nothing written");
    return;
  }
  TextWriter& w = r.ok("table put");
  w.put(" index=");
  w.put_i32(index);
  w.put(" count=");
  w.put_u32(count);
  w.put(" written=");
  w.put_u32(ts.points_written());
  w.put('/');
  w.put_u32(ts.upload_points());
}

void cmd_table_commit(Reply& r, TableStore& ts, const Token* tok, size_t n) {
  uint16_t want;
  if (n != 3 || !parse_hex16(tok[2].p, tok[2].n, &want)) {
    r.err(ErrorCode::kArg).put("usage: table commit <crc: 4 hex digits>");
    return;
  }
  if (table_busy(r, ts)) return;
  const uint32_t written = ts.points_written();
  const uint32_t points = ts.upload_points();
  uint16_t staged = 0;
  const TableResult res = ts.commit(want, &staged);
  if (res == TableResult::kNotOpen) {
    table_not_open(r);
    return;
  }
  if (res == TableResult::kIncomplete) {
    TextWriter& w = r.err(ErrorCode::kTable);
    w.put("incomplete: written ");
    w.put_u32(written);
    w.put('/');
    w.put_u32(points);
    w.put("; table unchanged");
    return;
  }
  if (res == TableResult::kCrcMismatch) {
    TextWriter& w = r.err(ErrorCode::kTable);
    w.put("crc=");
    w.put_hex(want, 4);
    w.put(" expected ");
    w.put_hex(staged, 4);
    w.put("; table unchanged");
    return;
  }
  put_table_head(r.ok("table commit"), ts.accepted());
}

void cmd_table_get(Reply& r, TableStore& ts, const Token* tok, size_t n) {
  int32_t index = 0;
  if (n > 3 || (n == 3 && !parse_int(tok[2].p, tok[2].n, &index))) {
    r.err(ErrorCode::kArg).put("usage: table get [<index>]");
    return;
  }
  if (table_busy(r, ts)) return;
  const Table& tb = ts.accepted();
  if (index < 0 || index >= tb.points) {
    TextWriter& w = r.err(ErrorCode::kRange);
    w.put("index=");
    w.put_i32(index);
    w.put(" allowed [0,");
    w.put_u32(tb.points);
    w.put(')');
    return;
  }
  TextWriter& w = r.ok("table get");
  put_table_head(w, tb);
  w.put(" index=");
  w.put_i32(index);
  w.put(" mv=");
  const uint32_t end = static_cast<uint32_t>(index) + kTableGetMax < tb.points
                           ? static_cast<uint32_t>(index) + kTableGetMax
                           : tb.points;
  for (uint32_t i = static_cast<uint32_t>(index); i < end; ++i) {
    if (i != static_cast<uint32_t>(index)) w.put(',');
    w.put_i32(tb.mv[i]);
  }
}

// true: the line was a table sub-command (handled); false: the mode command.
bool cmd_table_sub(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  if (n < 2) return false;
  TableStore& ts = t.tables();
  if (token_is(tok[1], "begin")) {
    cmd_table_begin(r, ts, tok, n);
  } else if (token_is(tok[1], "put")) {
    cmd_table_put(r, ts, tok, n);
  } else if (token_is(tok[1], "commit")) {
    cmd_table_commit(r, ts, tok, n);
  } else if (token_is(tok[1], "get")) {
    cmd_table_get(r, ts, tok, n);
  } else {
    return false;
  }
  return true;
}

void cmd_status(Reply& r, CommandTarget& t) {
  StatusView s;
  t.status(&s);
  const Config& cfg = t.accepted_config();
  TextWriter& w = r.ok("status");
  put_named(w, cfg, "mode", "mode");
  w.put(" lock=");
  w.put(lock_name(s.lock));
  w.put(" theta_rad=");
  w.put_fixed(s.theta_rad, 4);
  w.put(" freq_hz=");
  w.put_fixed(s.freq_hz, 3);
  w.put(" v_cmd_v=");
  w.put_fixed(s.v_cmd_v, 4);
  w.put(" dac_code=");
  w.put_u32(s.dac_code);
  w.put(" faults=");
  w.put_hex(s.faults_active, 1);
  w.put(" latched=");
  w.put_hex(s.faults_latched, 1);
  w.put(" overruns=");
  w.put_u32(s.overruns);
  w.put(" tele_drops=");
  w.put_u32(s.tele_drops);
  w.put(" rx_drops=");
  w.put_u32(s.rx_drops);
  w.put(" samples=");
  w.put_u32(s.samples);
  w.put(" tick=");
  w.put_u32(s.tick);
  const Table& tb = t.tables().accepted();
  w.put(" table_points=");
  w.put_u32(tb.points);
  w.put(" table_crc=");
  w.put_hex(tb.crc, 4);
  const CalState cs = t.cal_state();
  w.put(cs.source == CalSource::kFlash ? " cal=flash" : " cal=defaults");
  w.put(" cal_seq=");
  w.put_u32(cs.seq);
}

void cmd_id(Reply& r, CommandTarget& t) {
  TextWriter& w = r.ok("id");
  w.put(" proto=");
  w.put_u32(kProtocolVersion);
  w.put(" fw=");
  w.put(kFirmwareVersion);
  w.put(" build=");
  w.put(MEESO_BUILD_ID);
  w.put(" boot=");
  w.put_hex(t.boot_id(), 8);
  w.put(" board=");
  w.put(MEESO_BOARD_NAME);
  w.put(" port=");
  w.put(t.port_name());
  w.put(" table_crc=");
  w.put_hex(t.tables().accepted().crc, 4);
}

// The latest block of output read-back codes as volts at the IPMC (the host's
// self-test steps the output and reads this). Read-only: it changes nothing.
void cmd_loopback(Reply& r, CommandTarget& t) {
  LoopbackBlock b;
  if (!t.loopback(&b) || b.count == 0) {
    r.ok("loopback").put(" n=0");
    return;
  }
  const float mean_code = static_cast<float>(b.sum_codes) / static_cast<float>(b.count);
  TextWriter& w = r.ok("loopback");
  w.put(" volts=");
  w.put_fixed(loopback_volts_for_code(mean_code), 4);
  w.put(" code=");
  w.put_fixed(mean_code, 2);
  w.put(" n=");
  w.put_u32(b.count);
  w.put(" tick=");
  w.put_u32(b.end_tick);
}

// id, status, the mode commands (from the contract), then the other commands.
#define MEESO_X(id, name, prefix, keys) name " "
const char kHelp[] = "id status " MEESO_MODES(MEESO_X) "params param get set outcal save stream clear ping reset echo loopback help";
#undef MEESO_X

void dispatch(Reply& r, CommandTarget& t, const Token* tok, size_t n) {
  const Token& c = tok[0];
  for (size_t i = 0; i < sizeof kModes / sizeof kModes[0]; ++i) {
    if (token_is(c, kModes[i].command)) {
      if (kModes[i].mode == Mode::kTable && cmd_table_sub(r, t, tok, n)) return;
      if (kModes[i].mode == Mode::kOff && n > 1) {
        r.err(ErrorCode::kArg).put("off takes no arguments");
        return;
      }
      cmd_mode(r, t, kModes[i], tok, n);
      return;
    }
  }
  if (token_is(c, "set")) return cmd_set(r, t, tok, n);
  if (token_is(c, "echo")) return cmd_echo(r, t, tok, n);
  if (token_is(c, "outcal")) return cmd_outcal(r, t, tok, n);
  if (token_is(c, "get")) return cmd_get(r, t, tok, n);
  if (token_is(c, "param")) return cmd_param(r, t, tok, n);
  if (token_is(c, "stream")) return cmd_stream(r, t, tok, n);
  if (n > 1 && (token_is(c, "id") || token_is(c, "status") || token_is(c, "params") ||
                token_is(c, "clear") || token_is(c, "ping") || token_is(c, "reset") ||
                token_is(c, "help") || token_is(c, "save") || token_is(c, "loopback"))) {
    TextWriter& w = r.err(ErrorCode::kArg);
    w.put(c.p, c.n);
    w.put(" takes no arguments");
    return;
  }
  if (token_is(c, "id")) return cmd_id(r, t);
  if (token_is(c, "status")) return cmd_status(r, t);
  if (token_is(c, "save")) return cmd_save(r, t);
  if (token_is(c, "loopback")) return cmd_loopback(r, t);
  if (token_is(c, "params")) {
    TextWriter& w = r.ok("params");
    w.put(" count=");
    w.put_u32(static_cast<uint32_t>(param_count()));
    return;
  }
  if (token_is(c, "clear")) {
    if (refuse_if_busy(r, t)) return;
    StatusView s;
    t.status(&s);
    t.post_change(t.accepted_config(), true);
    TextWriter& w = r.ok("clear");
    w.put(" latched=");
    w.put_hex(s.faults_latched, 1);
    return;
  }
  if (token_is(c, "ping")) {
    StatusView s;
    t.status(&s);
    TextWriter& w = r.ok("ping");
    w.put(" tick=");
    w.put_u32(s.tick);
    return;
  }
  if (token_is(c, "reset")) {
    t.reset_after_reply();
    r.ok("reset");
    return;
  }
  if (token_is(c, "help")) {
    TextWriter& w = r.ok("help");
    w.put(' ');
    w.put(kHelp);
    return;
  }
  r.err(ErrorCode::kUnknown).put(c.p, c.n > 40 ? 40 : c.n);
}

}  // namespace

FrameStatus parse_frame(const char* line, size_t len, Frame* out) {
  out->id[0] = '\0';
  out->had_crc = false;
  out->body = line;
  out->body_len = 0;
  size_t start = 0;
  if (len > 0 && line[0] == '@') {
    size_t i = 1;
    while (i < len && is_id_char(line[i])) ++i;
    const size_t id_len = i - 1;
    if (id_len == 0 || id_len > kMaxIdLen || i >= len || line[i] != ' ') return FrameStatus::kBadId;
    memcpy(out->id, line + 1, id_len);
    out->id[id_len] = '\0';
    start = i + 1;
  }
  size_t end = len;
  const char* star = NULL;
  for (size_t i = start; i < len; ++i) {
    if (line[i] == '*') star = line + i;
  }
  if (star) {
    out->had_crc = true;
    const size_t crc_at = static_cast<size_t>(star - line);
    uint16_t want;
    if (!parse_hex16(star + 1, len - crc_at - 1, &want)) return FrameStatus::kBadCrc;
    if (crc16_ccitt(line, crc_at) != want) return FrameStatus::kBadCrc;
    end = crc_at;
  }
  out->body = line + start;
  out->body_len = end - start;
  return FrameStatus::kOk;
}

void finish_line(TextWriter& w) {
  const uint16_t crc = crc16_ccitt(w.data(), w.size());
  w.put('*');
  w.put_hex(crc, 4);
  w.put("\r\n");
}

void handle_line(CommandTarget& t, const char* line, size_t len, TextWriter& w) {
  Frame f;
  const FrameStatus fs = parse_frame(line, len, &f);
  Reply r(w, f.id);
  if (fs == FrameStatus::kBadId) {
    r.err(ErrorCode::kArg).put("bad request id: 1-8 letters or digits after @, then a space");
  } else if (fs == FrameStatus::kBadCrc) {
    r.err(ErrorCode::kCrc).put("checksum mismatch, line ignored");
  } else {
    Token tok[kMaxTokens];
    bool too_many;
    const size_t n = tokenize(f.body, f.body_len, tok, kMaxTokens, &too_many);
    if (too_many) {
      r.err(ErrorCode::kArg).put("too many arguments");
    } else if (n == 0) {
      r.err(ErrorCode::kArg).put("empty command; try help");
    } else {
      dispatch(r, t, tok, n);
    }
  }
  // Leave room for "*XXXX\r\n"; a reply that would not fit becomes an error
  // instead of a cut line (no command's reply is that long, this is a guard).
  if (w.overflow() || w.size() + 7 > kMaxReplyLen) r.err(ErrorCode::kArg).put("reply too long");
  finish_line(w);
}

void reply_too_long(const char* head, size_t len, TextWriter& w) {
  Frame f;
  f.id[0] = '\0';
  // Echo the id if the overlong line started with a well-formed one.
  if (len > 0 && head[0] == '@') {
    size_t i = 1;
    while (i < len && is_id_char(head[i])) ++i;
    if (i > 1 && i - 1 <= kMaxIdLen && i < len && head[i] == ' ') {
      memcpy(f.id, head + 1, i - 1);
      f.id[i - 1] = '\0';
    }
  }
  Reply r(w, f.id);
  r.err(ErrorCode::kTooLong).put("line longer than 120 bytes discarded");
  finish_line(w);
}

}  // namespace meeso
