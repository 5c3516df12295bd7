// The protocol layer alone, against a fake CommandTarget: framing, ids, CRC,
// every command's reply shape, coded errors, and "a rejected command posts
// nothing". Reply CRCs are checked by recomputing them over the reply text.
#include <gtest/gtest.h>

#include <string.h>

#include <string>

#include "crc16.h"
#include "params.h"
#include "protocol.h"

namespace {

using namespace meeso;

class FakeTarget : public CommandTarget {
 public:
  FakeTarget() : cfg(config_defaults()), pending(false), posts(0), clears(0), resets(0), link(10000000u) {
    memset(&st, 0, sizeof st);
  }
  const Config& accepted_config() const override { return cfg; }
  bool change_pending() const override { return pending; }
  void post_change(const Config& c, bool clear) override {
    cfg = c;
    ++posts;
    if (clear) ++clears;
  }
  void status(StatusView* out) const override { *out = st; }
  uint32_t boot_id() const override { return 0x0BADF00Du; }
  const char* port_name() const override { return "pipe"; }
  uint32_t link_bytes_per_s() const override { return link; }
  void reset_after_reply() override { ++resets; }
  TableStore& tables() override { return table_store; }
  CalState cal_state() const override { return saved; }
  CalSaveResult save_cal() override {
    ++saves;
    if (save_result == CalSaveResult::kOk) ++saved.seq;
    return save_result;
  }
  TableStore table_store;
  CalState saved = {CalSource::kDefaults, 0};
  CalSaveResult save_result = CalSaveResult::kOk;
  int saves = 0;

  Config cfg;
  StatusView st;
  bool pending;
  int posts;
  int clears;
  int resets;
  uint32_t link;
};

// Runs one line; checks the framing of the reply and returns it without "*crc\r\n".
std::string run(FakeTarget& t, const std::string& line) {
  char buf[kMaxReplyLen + 1];
  TextWriter w(buf, sizeof buf);
  handle_line(t, line.data(), line.size(), w);
  std::string r(w.data(), w.size());
  EXPECT_GE(r.size(), 7u);
  if (r.size() < 7) return r;
  EXPECT_EQ("\r\n", r.substr(r.size() - 2));
  EXPECT_EQ('*', r[r.size() - 7]);
  const std::string body = r.substr(0, r.size() - 7);
  uint16_t crc = 0;
  EXPECT_TRUE(parse_hex16(r.data() + r.size() - 6, 4, &crc));
  EXPECT_EQ(crc16_ccitt(body.data(), body.size()), crc) << r;
  EXPECT_EQ(std::string::npos, body.find('\n'));
  return body;
}

std::string with_crc(const std::string& s) {
  char hex[5];
  TextWriter w(hex, sizeof hex);
  w.put_hex(crc16_ccitt(s.data(), s.size()), 4);
  return s + "*" + hex;
}

bool starts(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

TEST(Protocol, IdReply) {
  FakeTarget t;
  const std::string r = run(t, "id");
  EXPECT_TRUE(starts(r, "ok id proto=1 fw=0.1.0 build=")) << r;
  EXPECT_NE(std::string::npos, r.find(" boot=0BADF00D board=native port=pipe")) << r;
}

TEST(Protocol, RequestIdIsEchoedAndCrcAccepted) {
  FakeTarget t;
  EXPECT_EQ("@7 ok set sine.amplitude_v=2.5", run(t, with_crc("@7 set sine.amplitude_v 2.5")));
  EXPECT_EQ(2.5f, t.cfg.law.sine_amplitude_v);
  EXPECT_EQ("@Ab3 ok params count=34", run(t, "@Ab3 params"));
  // Lower-case hex in the request CRC is fine too.
  std::string l = with_crc("@x ping");
  for (auto& c : l) c = static_cast<char>(tolower(c));
  l[0] = '@';
  EXPECT_TRUE(starts(run(t, l), "@x ok ping tick=")) << l;
}

TEST(Protocol, CrcMismatchIsRefusedWithTheIdAndChangesNothing) {
  FakeTarget t;
  std::string l = with_crc("@9 set dc.voltage_v 1");
  l[l.size() - 1] = (l[l.size() - 1] == '0') ? '1' : '0';
  EXPECT_TRUE(starts(run(t, l), "@9 err 6 E_CRC ")) << l;
  EXPECT_EQ(0, t.posts);
  EXPECT_TRUE(starts(run(t, "set dc.voltage_v 1*12"), "err 6 E_CRC "));
  EXPECT_TRUE(starts(run(t, "set dc.voltage_v 1*zzzz"), "err 6 E_CRC "));
  EXPECT_TRUE(starts(run(t, "set dc.voltage_v 1*"), "err 6 E_CRC "));
  EXPECT_EQ(0, t.posts);
}

TEST(Protocol, BadIds) {
  FakeTarget t;
  EXPECT_TRUE(starts(run(t, "@ ping"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "@123456789 ping"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "@a-b ping"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "@ab"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "@12345678 ping"), "@12345678 ok ping"));
}

TEST(Protocol, UnknownCommandAndEmptyBody) {
  FakeTarget t;
  EXPECT_EQ("err 1 E_UNKNOWN frobnicate", run(t, "frobnicate"));
  EXPECT_EQ("err 1 E_UNKNOWN STATUS", run(t, "STATUS"));
  EXPECT_TRUE(starts(run(t, "@5 "), "@5 err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "   "), "err 2 E_ARG "));
}

TEST(Protocol, ModeCommandsReportEveryKeyAndKeepOmittedOnes) {
  FakeTarget t;
  EXPECT_EQ("ok sine amplitude_v=2 phase_deg=90 offset_v=0", run(t, "sine amplitude_v=2 phase_deg=90"));
  EXPECT_EQ(Mode::kSine, t.cfg.mode);
  EXPECT_EQ("ok sine amplitude_v=2 phase_deg=90 offset_v=-0.5", run(t, "sine offset_v=-0.5"));
  EXPECT_EQ("ok square amplitude_v=3 phase_deg=270 duty=0.5", run(t, "square"));
  EXPECT_EQ(Mode::kSquare, t.cfg.mode);
  EXPECT_EQ("ok square amplitude_v=1.5 phase_deg=-45 duty=0.25",
            run(t, "square   amplitude_v=1.5  duty=0.25 phase_deg=-45"));
  EXPECT_EQ("ok delay samples=100 amplitude_v=3", run(t, "delay samples=100"));
  EXPECT_EQ(Mode::kDelay, t.cfg.mode);
  EXPECT_EQ("ok dc voltage_v=-2.25", run(t, "dc -2.25"));
  EXPECT_EQ("ok dc voltage_v=1", run(t, "dc voltage_v=1"));
  EXPECT_EQ(Mode::kDc, t.cfg.mode);
  EXPECT_EQ("ok off", run(t, "off"));
  EXPECT_EQ(Mode::kOff, t.cfg.mode);
  EXPECT_EQ(2.0f, t.cfg.law.sine_amplitude_v);  // other laws' settings survive
}

TEST(Protocol, ModeCommandValidatesEveryKeyBeforeApplyingAny) {
  FakeTarget t;
  const Config before = t.cfg;
  EXPECT_EQ("err 3 E_RANGE sine.amplitude_v=5 allowed [0,3]", run(t, "sine amplitude_v=5"));
  EXPECT_EQ("err 3 E_RANGE sine.phase_deg=400 allowed [-360,360]", run(t, "sine amplitude_v=1 phase_deg=400"));
  EXPECT_TRUE(starts(run(t, "sine amplitude_v=1 frequency=3"), "err 1 E_UNKNOWN ")) << run(t, "sine frequency=3");
  EXPECT_TRUE(starts(run(t, "square duty=half"), "err 2 E_ARG square.duty=half"));
  EXPECT_TRUE(starts(run(t, "square 0.5"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "dc"), "ok dc"));  // no key: switches mode, keeps the value
  t.cfg = before;
  t.posts = 0;
  EXPECT_TRUE(starts(run(t, "dc 1 2"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "dc 4"), "err 3 E_RANGE dc.voltage_v=4 allowed [-3,3]"));
  EXPECT_TRUE(starts(run(t, "off now"), "err 2 E_ARG "));
  EXPECT_EQ("err 2 E_ARG off takes no arguments", run(t, "off amplitude_v=1"));
  EXPECT_TRUE(starts(run(t, "delay samples=0"), "err 3 E_RANGE delay.samples=0 allowed [1,2000]"));
  EXPECT_EQ(0, memcmp(&before, &t.cfg, sizeof before));
  EXPECT_EQ(0, t.posts);
}

TEST(Protocol, GetSetParam) {
  FakeTarget t;
  EXPECT_EQ("ok get square.phase_deg=270", run(t, "get square.phase_deg"));
  EXPECT_EQ("ok get mode=off", run(t, "get mode"));
  EXPECT_EQ("ok set delay.axis=x", run(t, "set delay.axis x"));
  EXPECT_EQ("ok get delay.axis=x", run(t, "get delay.axis"));
  EXPECT_EQ("ok set mode=sine", run(t, "set mode sine"));
  EXPECT_EQ("err 1 E_UNKNOWN nope", run(t, "get nope"));
  EXPECT_EQ("err 1 E_UNKNOWN nope", run(t, "set nope 1"));
  EXPECT_TRUE(starts(run(t, "set dc.voltage_v"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "get"), "err 2 E_ARG "));
  EXPECT_EQ("err 3 E_RANGE delay.axis=z allowed x|y", run(t, "set delay.axis z"));
  EXPECT_EQ("err 3 E_RANGE delay.invert=2 allowed 0|1", run(t, "set delay.invert 2"));
  EXPECT_EQ("ok param index=0 name=mode type=e unit=- min=0 max=5 value=sine default=off ro=0 meaning=active voltage law", run(t, "param 0"));
  EXPECT_EQ("ok param index=8 name=delay.samples type=i unit=tick min=1 max=2000 value=250 default=250 ro=0 "
            "meaning=Eq. 13's k in 1 ms ticks (the paper's 250: a quarter turn at 1 Hz)", run(t, "param 8"));
  EXPECT_EQ("ok param index=15 name=cal.w_xx type=f unit=1/uT min=-1 max=1 value=0.001 default=0.001 ro=0 "
            "meaning=whitening matrix W, row x col x (identity/1000: ~1 mT -> unit circle)", run(t, "param 15"));
  EXPECT_EQ("err 3 E_RANGE index=34 allowed [0,33]", run(t, "param 34"));
  EXPECT_TRUE(starts(run(t, "param x"), "err 2 E_ARG "));
}

TEST(Protocol, CrossFieldRejections) {
  FakeTarget t;
  const Config before = t.cfg;
  EXPECT_TRUE(starts(run(t, "set sensor.dig_filt 1"), "err 3 E_RANGE sensor.osr=0 sensor.dig_filt=1 "));
  EXPECT_TRUE(starts(run(t, "outcal 0 -3 0 3"),
                     "err 3 E_RANGE out.cal_code_a=0 out.cal_volts_a=-3 out.cal_code_b=0 out.cal_volts_b=3 "));
  EXPECT_EQ(0, memcmp(&before, &t.cfg, sizeof before));
  // The same pair becomes legal through another order of edits.
  EXPECT_EQ("ok set sensor.osr=1", run(t, "set sensor.osr 1"));
  EXPECT_EQ("ok set sensor.dig_filt=1", run(t, "set sensor.dig_filt 1"));
}

TEST(Protocol, OutputCalibrationIsReadOnlyToSet) {
  FakeTarget t;
  const Config before = t.cfg;
  for (const char* line : {"set out.cal_code_a 100", "set out.cal_volts_a -2.9", "set out.cal_code_b 4000",
                           "set out.cal_volts_b 2.95"}) {
    const std::string r = run(t, line);
    EXPECT_TRUE(starts(r, "err 8 E_READONLY out.cal_")) << r;
    EXPECT_NE(std::string::npos, r.find("outcal <code_a> <volts_a> <code_b> <volts_b>")) << r;
  }
  EXPECT_EQ(0, t.posts);
  EXPECT_EQ(0, memcmp(&before, &t.cfg, sizeof before));
  EXPECT_EQ("ok get out.cal_volts_a=-3", run(t, "get out.cal_volts_a"));
  EXPECT_EQ("ok param index=21 name=out.cal_volts_a type=f unit=V min=-20 max=20 value=-3 default=-3 ro=1 "
            "meaning=volts measured at the IPMC for point A (written by outcal)", run(t, "param 21"));
  // Other parameters in the same group stay writable.
  EXPECT_EQ("ok set out.limit_v=2.5", run(t, "set out.limit_v 2.5"));
}

TEST(Protocol, OutcalAppliesAllFourInOneChange) {
  FakeTarget t;
  EXPECT_EQ("@7 ok outcal cal_code_a=100 cal_volts_a=-2.9 cal_code_b=4000 cal_volts_b=2.95",
            run(t, "@7 outcal 100 -2.9 4000 2.95"));
  EXPECT_EQ(1, t.posts);  // one mailbox change, never a half-written calibration
  EXPECT_EQ(100, t.cfg.out.cal_code_a);
  EXPECT_EQ(-2.9f, t.cfg.out.cal_volts_a);
  EXPECT_EQ(4000, t.cfg.out.cal_code_b);
  EXPECT_EQ(2.95f, t.cfg.out.cal_volts_b);
  EXPECT_EQ("ok get out.cal_code_b=4000", run(t, "get out.cal_code_b"));
  // Hex codes as for any integer parameter; an inverted stage is a valid calibration.
  EXPECT_EQ("ok outcal cal_code_a=16 cal_volts_a=3 cal_code_b=4095 cal_volts_b=-3", run(t, "outcal 0x10 3 4095 -3"));
  EXPECT_EQ(2, t.posts);
}

TEST(Protocol, OutcalRejectionsChangeNothing) {
  FakeTarget t;
  const Config before = t.cfg;
  struct {
    const char* line;
    const char* reply_start;
  } cases[] = {
      {"outcal", "err 2 E_ARG usage: outcal <code_a> <volts_a> <code_b> <volts_b>"},
      {"outcal 0 -3 4095", "err 2 E_ARG usage: outcal "},
      {"outcal 0 -3 4095 3 1", "err 2 E_ARG usage: outcal "},
      {"outcal 4096 -3 4095 3", "err 3 E_RANGE out.cal_code_a=4096 allowed [0,4095]"},
      {"outcal 0 -3 4095 21", "err 3 E_RANGE out.cal_volts_b=21 allowed [-20,20]"},
      {"outcal 0 -20.5 4095 3", "err 3 E_RANGE out.cal_volts_a=-20.5 allowed [-20,20]"},
      {"outcal 0.5 -3 4095 3", "err 2 E_ARG out.cal_code_a=0.5 not an integer"},
      {"outcal 0 nan 4095 3", "err 2 E_ARG out.cal_volts_a=nan not a number"},
      {"outcal 100 -3 100 3", "err 3 E_RANGE out.cal_code_a=100 out.cal_volts_a=-3 out.cal_code_b=100 "},
      // 0 V not reachable in 0..4095 (both points positive, shallow slope)
      {"outcal 0 1 4095 2", "err 3 E_RANGE out.cal_code_a=0 out.cal_volts_a=1 "},
      // |slope| 1 V/code: far above 100 mV/code
      {"outcal 2000 -1 2001 0", "err 3 E_RANGE "},
  };
  for (const auto& c : cases) {
    const std::string r = run(t, c.line);
    EXPECT_TRUE(starts(r, c.reply_start)) << c.line << " -> " << r;
  }
  EXPECT_EQ(0, t.posts);
  EXPECT_EQ(0, memcmp(&before, &t.cfg, sizeof before));
  t.pending = true;
  EXPECT_TRUE(starts(run(t, "outcal 100 -2.9 4000 2.95"), "err 4 E_BUSY "));
  EXPECT_EQ(0, t.posts);
}

TEST(Protocol, BusyRefusesChangesButNotReads) {
  FakeTarget t;
  t.pending = true;
  EXPECT_TRUE(starts(run(t, "@1 set dc.voltage_v 1"), "@1 err 4 E_BUSY "));
  EXPECT_TRUE(starts(run(t, "sine"), "err 4 E_BUSY "));
  EXPECT_TRUE(starts(run(t, "off"), "err 4 E_BUSY "));
  EXPECT_TRUE(starts(run(t, "stream 10"), "err 4 E_BUSY "));
  EXPECT_TRUE(starts(run(t, "clear"), "err 4 E_BUSY "));
  EXPECT_EQ(0, t.posts);
  EXPECT_TRUE(starts(run(t, "get mode"), "ok get"));
  EXPECT_TRUE(starts(run(t, "status"), "ok status"));
  EXPECT_TRUE(starts(run(t, "ping"), "ok ping"));
}

TEST(Protocol, StreamAppliesTheQuantisedAndCappedRate) {
  FakeTarget t;
  EXPECT_EQ("ok stream rate_hz=333", run(t, "stream 300"));
  EXPECT_EQ(3, t.cfg.tele.decimation);
  t.link = 11520;  // the programming port at 115200 baud
  const std::string r = run(t, "stream 1000");
  ASSERT_TRUE(starts(r, "ok stream rate_hz=")) << r;
  const int applied = atoi(r.c_str() + strlen("ok stream rate_hz="));
  EXPECT_LE(applied, 144);
  EXPECT_GT(applied, 0);
  EXPECT_EQ("ok stream rate_hz=0", run(t, "stream 0"));
  EXPECT_TRUE(starts(run(t, "stream 2000"), "err 3 E_RANGE tele.rate_hz=2000 allowed [0,1000]"));
  EXPECT_TRUE(starts(run(t, "stream fast"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "stream"), "err 2 E_ARG "));
}

TEST(Protocol, StatusClearPingResetHelp) {
  FakeTarget t;
  t.st.lock = 2;
  t.st.theta_rad = 4.71239f;
  t.st.freq_hz = -1.0f;
  t.st.v_cmd_v = 3.0f;
  t.st.dac_code = 4095;
  t.st.faults_active = 0x4;
  t.st.faults_latched = 0x5;
  t.st.tick = 40211;
  EXPECT_EQ(
      "ok status mode=off lock=locked theta_rad=4.7124 freq_hz=-1.000 v_cmd_v=3.0000 dac_code=4095 "
      "faults=4 latched=5 overruns=0 tele_drops=0 rx_drops=0 samples=0 tick=40211 "
      "table_points=1 table_crc=FBAC cal=defaults cal_seq=0",
      run(t, "status"));
  t.saved.source = CalSource::kFlash;
  t.saved.seq = 7;
  EXPECT_TRUE(run(t, "status").find(" table_crc=FBAC cal=flash cal_seq=7") != std::string::npos);
  EXPECT_EQ("ok clear latched=5", run(t, "clear"));
  EXPECT_EQ(1, t.clears);
  EXPECT_EQ("ok ping tick=40211", run(t, "ping"));
  EXPECT_EQ("ok reset", run(t, "reset"));
  EXPECT_EQ(1, t.resets);
  const std::string h = run(t, "help");
  for (const char* c : {"id", "status", "off", "dc", "sine", "square", "delay", "params", "param", "get", "set",
                        "outcal", "stream", "clear", "ping", "reset", "help"}) {
    EXPECT_NE(std::string::npos, (h + " ").find(std::string(" ") + c + " ")) << c;
  }
  EXPECT_TRUE(starts(run(t, "ping now"), "err 2 E_ARG "));
  EXPECT_TRUE(starts(run(t, "reset please"), "err 2 E_ARG "));
  EXPECT_EQ(1, t.resets);
}

TEST(Protocol, SaveOnlyWhileOffAndNotBusy) {
  FakeTarget t;
  EXPECT_EQ("ok save cal_seq=1", run(t, "save"));
  EXPECT_EQ(1, t.saves);
  t.cfg.mode = Mode::kSine;
  EXPECT_EQ("err 10 E_SAVE mode=sine: save only while off (send off first); flash unchanged", run(t, "save"));
  t.cfg.mode = Mode::kOff;
  t.pending = true;
  EXPECT_TRUE(starts(run(t, "save"), "err 4 E_BUSY "));
  t.pending = false;
  EXPECT_TRUE(starts(run(t, "save 1"), "err 2 E_ARG "));
  EXPECT_EQ(1, t.saves) << "no refused save reached the flash";
  t.save_result = CalSaveResult::kFlashError;
  EXPECT_TRUE(starts(run(t, "save"), "err 10 E_SAVE flash write failed"));
  t.save_result = CalSaveResult::kNoFlash;
  EXPECT_EQ("err 10 E_SAVE this board has no calibration flash", run(t, "save"));
  EXPECT_EQ(0, t.posts) << "save changes no configuration";
  EXPECT_NE(std::string::npos, (run(t, "help") + " ").find(" save "));
}

TEST(Protocol, TheLongestStatusFitsALine) {
  FakeTarget t;
  t.cfg.mode = Mode::kSquare;
  t.st.lock = 1;  // "acquiring"
  t.st.theta_rad = -3.14159f;
  t.st.freq_hz = -1000.0f;
  t.st.v_cmd_v = -3.0f;
  t.st.dac_code = 4095;
  t.st.faults_active = t.st.faults_latched = 0x7F;
  t.st.overruns = t.st.tele_drops = t.st.rx_drops = t.st.samples = t.st.tick = 0xFFFFFFFFu;
  t.saved.source = CalSource::kFlash;
  t.saved.seq = 0xFFFFFFFFu;
  const std::string r = run(t, "@abcd1234 status");
  EXPECT_TRUE(starts(r, "@abcd1234 ok status mode=square")) << r;
  EXPECT_NE(std::string::npos, r.find(" tick=4294967295 ")) << r;
  EXPECT_NE(std::string::npos, r.find(" cal=flash cal_seq=4294967295")) << r;
}

TEST(Protocol, TooLongReplyEchoesAWellFormedId) {
  char buf[kMaxReplyLen + 1];
  TextWriter w(buf, sizeof buf);
  const std::string head = "@k9 set " + std::string(120, 'a');
  reply_too_long(head.data(), 120, w);
  EXPECT_TRUE(starts(std::string(w.data()), "@k9 err 7 E_TOOLONG ")) << w.data();
  TextWriter w2(buf, sizeof buf);
  reply_too_long("xxxx", 4, w2);
  EXPECT_TRUE(starts(std::string(w2.data()), "err 7 E_TOOLONG ")) << w2.data();
}

TEST(Protocol, TooManyTokens) {
  FakeTarget t;
  std::string l = "sine";
  for (int i = 0; i < 20; ++i) l += " amplitude_v=1";
  EXPECT_TRUE(starts(run(t, l), "err 2 E_ARG "));
  EXPECT_EQ(0, t.posts);
}

TEST(Protocol, ParseFrameSplitsIdBodyCrc) {
  Frame f;
  const std::string l = with_crc("@q set a b");
  ASSERT_EQ(FrameStatus::kOk, parse_frame(l.data(), l.size(), &f));
  EXPECT_STREQ("q", f.id);
  EXPECT_EQ("set a b", std::string(f.body, f.body_len));
  EXPECT_TRUE(f.had_crc);
  ASSERT_EQ(FrameStatus::kOk, parse_frame("status", 6, &f));
  EXPECT_STREQ("", f.id);
  EXPECT_FALSE(f.had_crc);
}

}  // namespace
