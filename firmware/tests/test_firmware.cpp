// The composed firmware through a virtual Due: boot state, every mode, the
// "rejections change nothing" rule, E_BUSY, framing errors, telemetry drops,
// sensor loss and recovery, host timeout, reset, and a randomized safety test.
#include <gtest/gtest.h>

#include <math.h>
#include <string.h>

#include <string>

#include "meeso_native.h"
#include "vdue_harness.h"

namespace {

using meeso_test::Harness;

bool starts(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

std::string with_crc_broken(const std::string& s) {
  std::string l = meeso_test::with_crc(s);
  l[l.size() - 1] = l[l.size() - 1] == '0' ? '1' : '0';
  return l;
}

// Volts for one DAC LSB under the default calibration (6 V over 4095 codes).
const double kLsbV = 6.0 / 4095.0;

// Small deterministic PRNG for the randomized tests (xorshift64*).
struct Rng {
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed * 2654435761u + 1u) {}
  uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ull;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(next() >> 11) / 9007199254740992.0); }
  size_t below(size_t n) { return static_cast<size_t>(next() % n); }
};

TEST(Firmware, BootsOffAtZeroVoltsWithTheAmplifierOff) {
  Harness h;
  EXPECT_TRUE(h.due.dac_code() == 2047 || h.due.dac_code() == 2048) << h.due.dac_code();
  EXPECT_LE(fabs(h.due.v_out()), kLsbV);
  EXPECT_FALSE(h.due.board().amp_enable());
  h.step(1);
  ASSERT_EQ(1u, h.events.size());
  EXPECT_TRUE(starts(h.events[0], "! boot proto=1 fw=0.1.0 build=")) << h.events[0];
  EXPECT_NE(std::string::npos, h.events[0].find(" board=native"));
  for (int i = 0; i < 200; ++i) {
    h.step();
    ASSERT_LE(fabs(h.due.v_out()), kLsbV) << "tick " << i;
    ASSERT_FALSE(h.due.board().amp_enable());
  }
  const std::string st = h.request("status");
  EXPECT_TRUE(starts(st, "ok status mode=off ")) << st;
  EXPECT_EQ(meeso::Mode::kOff, h.due.fw().config().mode);
}

TEST(Firmware, EveryModeIsSetAndReadBack) {
  Harness h;
  struct {
    const char* cmd;
    const char* reply;
    const char* mode;
  } cases[] = {
      {"dc 1.5", "ok dc voltage_v=1.5", "dc"},
      {"sine amplitude_v=2 phase_deg=45 offset_v=0.5", "ok sine amplitude_v=2 phase_deg=45 offset_v=0.5", "sine"},
      {"square amplitude_v=2.5 phase_deg=270 duty=0.4", "ok square amplitude_v=2.5 phase_deg=270 duty=0.4",
       "square"},
      {"delay samples=300 amplitude_v=1", "ok delay samples=300 amplitude_v=1", "delay"},
      {"off", "ok off", "off"},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(c.reply, h.request(c.cmd));
    h.step(2);
    EXPECT_EQ(std::string("ok get mode=") + c.mode, h.request("get mode"));
    EXPECT_TRUE(starts(h.request("status"), std::string("ok status mode=") + c.mode + " "));
  }
  EXPECT_EQ("ok get sine.phase_deg=45", h.request("get sine.phase_deg"));
  EXPECT_EQ("ok get square.duty=0.4", h.request("get square.duty"));
  EXPECT_EQ("ok get delay.samples=300", h.request("get delay.samples"));
  EXPECT_EQ("ok get dc.voltage_v=1.5", h.request("get dc.voltage_v"));
  EXPECT_EQ(300, h.due.fw().config().law.delay_samples);  // reached the tick's config
}

TEST(Firmware, DcDrivesTheDacAndOffReleasesIt) {
  Harness h;
  EXPECT_EQ("ok dc voltage_v=2", h.request("dc 2"));
  h.step(3);
  EXPECT_NEAR(2.0, h.due.v_out(), kLsbV);
  EXPECT_TRUE(h.due.board().amp_enable());
  EXPECT_EQ("ok off", h.request("off"));
  h.step(3);
  EXPECT_LE(fabs(h.due.v_out()), kLsbV);
  EXPECT_FALSE(h.due.board().amp_enable());
}

TEST(Firmware, RejectedCommandsChangeNeitherConfigNorDacCodes) {
  // Two identical virtual Dues (same seed, same field); only one hears the bad commands.
  Harness a(5), b(5);
  meeso_test::DipoleSource src_a, src_b;
  a.due.sensor().set_field_source(&src_a);
  b.due.sensor().set_field_source(&src_b);
  for (Harness* h : {&a, &b}) {
    ASSERT_EQ("ok sine amplitude_v=2.5 phase_deg=30 offset_v=0", h->request("sine amplitude_v=2.5 phase_deg=30"));
    h->step(300);
  }
  ASSERT_EQ(a.config_dump(), b.config_dump());
  const std::string bad[] = {
      "sine amplitude_v=5",
      "sine amplitude_v=1 phase_deg=999",
      "square duty=2",
      "dc 3.5",
      "dc -nan",
      "delay samples=0",
      "delay samples=2001 amplitude_v=1",
      "set sensor.dig_filt 0",
      "set sensor.osr 9",
      "outcal 0 -3 0 3",
      "outcal 0 -3 4095 30",
      "outcal 0 1 4095 2",
      "set out.cal_code_b 0",
      "set out.cal_volts_b -3",
      "set out.limit_v 4",
      "set cal.w_xx 2",
      "set mode warp",
      "set tele.rate_hz 5000",
      "set nosuch 1",
      "get",
      "frobnicate",
      "off now",
      "stream -1",
      "sine amplitude_v",
      with_crc_broken("set dc.voltage_v 1"),
      "@toolongid123 dc 1",
      std::string(150, 'q'),
  };
  for (const std::string& cmd : bad) {
    const size_t before = a.replies.size();
    a.send(cmd);
    b.step(0);
    for (int i = 0; i < 3; ++i) {
      a.step();
      b.step();
    }
    ASSERT_EQ(before + 1, a.replies.size()) << cmd;
    EXPECT_TRUE(starts(a.replies.back(), "err ")) << cmd << " -> " << a.replies.back();
    EXPECT_EQ(a.config_dump(), b.config_dump()) << cmd;
    EXPECT_EQ(a.due.dac_code(), b.due.dac_code()) << cmd;
  }
  for (int i = 0; i < 500; ++i) {
    a.step();
    b.step();
    ASSERT_EQ(a.due.dac_code(), b.due.dac_code()) << "tick " << i;
  }
}

TEST(Firmware, BusyWhileAChangeWaitsForTheTick) {
  Harness h;
  h.step(2);
  h.send("@a set dc.voltage_v 1");
  h.send("@b set dc.voltage_v 2");
  h.due.service();  // first command: accepted, posted
  h.due.service();  // second, before any tick: busy
  h.drain();
  ASSERT_GE(h.replies.size(), 2u);
  EXPECT_EQ("@a ok set dc.voltage_v=1", h.replies[h.replies.size() - 2]);
  EXPECT_TRUE(starts(h.replies.back(), "@b err 4 E_BUSY ")) << h.replies.back();
  h.step(2);
  EXPECT_EQ(1.0f, h.due.fw().config().law.dc_voltage_v);
  EXPECT_EQ("@b ok set dc.voltage_v=2", h.request("@b set dc.voltage_v 2"));  // the retry works
  h.step(1);
  EXPECT_EQ(2.0f, h.due.fw().config().law.dc_voltage_v);
}

TEST(Firmware, OversizedLinesGarbageAndCrcErrors) {
  Harness h;
  h.step(2);
  const std::string before = h.config_dump();
  EXPECT_TRUE(starts(h.request("@z1 set dc.voltage_v " + std::string(200, '1')), "@z1 err 7 E_TOOLONG "));
  std::string junk;
  for (int i = 0; i < 90; ++i) junk.push_back(static_cast<char>(0x80 + (i * 7) % 120));
  h.send_raw(junk);
  h.send_raw("\r\n");
  h.step(3);
  EXPECT_EQ("@g1 ok ping tick=", h.request("@g1 ping").substr(0, 17));
  std::string bad = meeso_test::with_crc("@c1 dc 2");
  bad[bad.size() - 1] = bad[bad.size() - 1] == 'A' ? 'B' : 'A';
  EXPECT_TRUE(starts(h.request(bad), "@c1 err 6 E_CRC ")) << bad;
  EXPECT_EQ(before, h.config_dump());
  EXPECT_EQ("@c2 ok dc voltage_v=2", h.request(meeso_test::with_crc("@c2 dc 2")));
}

TEST(Firmware, ExactlyOneReplyPerRequestLine) {
  Harness h;
  h.step(2);
  const char* lines[] = {"id", "status", "ping", "params", "param 3", "get mode", "help", "bogus", "set x 1",
                         "stream 0", "clear", "dc 0.5", "off"};
  size_t n = 0;
  for (const char* l : lines) {
    h.send(l);
    ++n;
  }
  h.step(40);
  EXPECT_EQ(n, h.replies.size());
}

TEST(Firmware, TelemetrySequenceCountsDropsWhenTheLinkIsFull) {
  Harness h;
  h.step(2);
  EXPECT_EQ("ok stream rate_hz=1000", h.request("stream 1000"));
  h.step(100);
  ASSERT_GE(h.frames.size(), 95u);
  for (size_t i = 1; i < h.frames.size(); ++i) ASSERT_EQ(h.frames[i - 1].seq + 1, h.frames[i].seq);
  const size_t got_before = h.frames.size();
  h.due.board().set_link(0, false);  // the host stops reading
  h.step(300);
  EXPECT_EQ(got_before, h.frames.size());
  h.due.board().set_link(0, true);
  h.step(100);
  // The device FIFO drained what fitted; then frames resumed with a gap.
  size_t gaps = 0;
  uint32_t missing = 0;
  for (size_t i = 1; i < h.frames.size(); ++i) {
    if (h.frames[i].seq != h.frames[i - 1].seq + 1) {
      ++gaps;
      missing += h.frames[i].seq - h.frames[i - 1].seq - 1;
    }
  }
  EXPECT_EQ(1u, gaps);
  EXPECT_GT(missing, 200u);
  EXPECT_EQ(missing, h.due.fw().tele_drops());
  EXPECT_EQ(h.due.fw().tele_frames(), h.frames.back().seq + 1);  // every generated frame got a seq
  const std::string st = h.request("status");
  EXPECT_NE(std::string::npos, st.find(" tele_drops=" + std::to_string(missing) + " ")) << st;
  // The device kept its replies: nothing lost but telemetry.
  EXPECT_TRUE(starts(h.request("ping"), "ok ping"));
}

TEST(Firmware, TelemetryFramesCarryTheTicksState) {
  Harness h;
  h.step(50);
  ASSERT_EQ("ok dc voltage_v=1.5", h.request("dc 1.5"));
  ASSERT_EQ("ok stream rate_hz=1000", h.request("stream 1000"));
  h.frames.clear();
  std::vector<uint16_t> dac;  // DAC code after each tick
  std::vector<uint32_t> tick;
  for (int i = 0; i < 200; ++i) {
    h.step();
    dac.push_back(h.due.dac_code());
    tick.push_back(h.due.fw().ticks());
  }
  ASSERT_GE(h.frames.size(), 190u);
  size_t matched = 0;
  for (const auto& f : h.frames) {
    EXPECT_NEAR(1.5, f.v, kLsbV);
    EXPECT_EQ(0u, f.faults);
    // The frame's dac_code is the code for the next edge: the DAC shows it one tick later.
    for (size_t i = 0; i + 1 < tick.size(); ++i) {
      if (tick[i] == f.tick + 1) {
        EXPECT_EQ(dac[i + 1], f.code) << "frame tick " << f.tick;
        ++matched;
      }
    }
  }
  EXPECT_GT(matched, 150u);
  // 50 Hz: every 20th tick.
  ASSERT_EQ("ok stream rate_hz=50", h.request("stream 50"));
  h.step(5);
  h.frames.clear();
  h.step(1000);
  EXPECT_NEAR(50.0, static_cast<double>(h.frames.size()), 1.0);
  for (size_t i = 1; i < h.frames.size(); ++i) EXPECT_EQ(20u, h.frames[i].tick - h.frames[i - 1].tick);
}

TEST(Firmware, TelemetryRateIsCappedOnASlowLink) {
  Harness h;
  h.due.board().set_link(12, true);  // ~115200 baud: 12 bytes per ms
  h.step(5);
  // 12000 B/s / 80 B per frame = 150 frames/s at most.
  const std::string r = h.request("stream 1000", 50);
  ASSERT_TRUE(starts(r, "ok stream rate_hz=")) << r;
  const int applied = atoi(r.c_str() + 18);
  EXPECT_LE(applied, 150);
  EXPECT_GE(applied, 100);
  const size_t before = h.frames.size();
  h.step(1000);
  const size_t got = h.frames.size() - before;
  EXPECT_GE(got, static_cast<size_t>(applied) * 9 / 10);
  EXPECT_EQ(0u, h.due.fw().tele_drops());  // the capped rate fits the link
}

TEST(Firmware, SensorUnplugZeroesTheOutputWithinTwoTicksAndRecovers) {
  Harness h;
  h.step(100);
  ASSERT_EQ(0u, h.due.fw().faults_active());
  ASSERT_EQ("ok dc voltage_v=2", h.request("dc 2"));
  h.step(5);
  const uint16_t on_code = h.due.dac_code();
  ASSERT_NEAR(2.0, h.due.v_out(), kLsbV);
  meeso_native_fault unplug = MEESO_FAULT_UNPLUG;
  meeso::apply_native_fault(h.due.bus(), h.due.sensor(), unplug, true);
  h.step(2);
  EXPECT_LE(fabs(h.due.v_out()), kLsbV) << "0 V within 2 ticks of the unplug";
  EXPECT_FALSE(h.due.board().amp_enable());
  EXPECT_NE(0u, h.due.fw().faults_active() & meeso::kSensorFaultMask);
  h.step(50);
  for (int i = 0; i < 50; ++i) {
    h.step();
    ASSERT_LE(fabs(h.due.v_out()), kLsbV);
  }
  bool raised = false;
  for (const auto& e : h.events) raised |= starts(e, "! fault raised=");
  EXPECT_TRUE(raised);
  EXPECT_EQ("ok get mode=dc", h.request("get mode"));  // the mode is kept
  meeso::apply_native_fault(h.due.bus(), h.due.sensor(), unplug, false);
  int back = -1;
  for (int i = 0; i < 500 && back < 0; ++i) {
    h.step();
    if (h.due.dac_code() == on_code) back = i;
  }
  ASSERT_GE(back, 0) << "output never resumed";
  EXPECT_LT(back, 200);
  EXPECT_EQ(0u, h.due.fw().faults_active());
  EXPECT_NE(0u, h.due.fw().faults_latched());
  bool cleared = false;
  for (const auto& e : h.events) cleared |= starts(e, "! fault cleared=");
  EXPECT_TRUE(cleared);
  const std::string c = h.request("clear");
  EXPECT_TRUE(starts(c, "ok clear latched=")) << c;
  EXPECT_NE("ok clear latched=0", c);
  h.step(2);
  EXPECT_EQ(0u, h.due.fw().faults_latched());
}

TEST(Firmware, EverySensorFaultZeroesTheOutputWithinTwoTicks) {
  const int faults[] = {MEESO_FAULT_NAK, MEESO_FAULT_STUCK_BUS, MEESO_FAULT_UNPLUG};
  for (int f : faults) {
    Harness h;
    h.step(100);
    ASSERT_EQ("ok dc voltage_v=-2.5", h.request("dc -2.5"));
    h.step(5);
    ASSERT_NEAR(-2.5, h.due.v_out(), kLsbV);
    meeso::apply_native_fault(h.due.bus(), h.due.sensor(), f, true);
    h.step(2);
    EXPECT_LE(fabs(h.due.v_out()), kLsbV) << "fault " << f;
  }
}

TEST(Firmware, HostTimeoutSwitchesOff) {
  Harness h;
  h.step(50);
  ASSERT_EQ("ok set sup.host_timeout_ms=100", h.request("set sup.host_timeout_ms 100"));
  ASSERT_EQ("ok dc voltage_v=1", h.request("dc 1"));
  h.step(50);
  EXPECT_NEAR(1.0, h.due.v_out(), kLsbV);  // the host spoke recently
  h.step(200);
  EXPECT_LE(fabs(h.due.v_out()), kLsbV);
  EXPECT_EQ("ok get mode=off", h.request("get mode"));
  EXPECT_NE(0u, h.due.fw().faults_latched() & meeso::kFaultHostTimeout);
  // The host is back (it just sent `get`): the output stays OFF until a new mode
  // command, it does not come back by itself (docs/safety.md).
  h.step(20);
  EXPECT_LE(fabs(h.due.v_out()), kLsbV);
  EXPECT_EQ(meeso::Mode::kOff, h.due.fw().config().mode);
}

TEST(Firmware, ResetRebootsWithANewBootIdAndDefaults) {
  Harness h;
  h.step(2);
  const std::string id1 = h.request("id");
  ASSERT_EQ("ok set square.duty=0.3", h.request("set square.duty 0.3"));
  h.step(1);
  EXPECT_EQ("ok reset", h.request("reset"));
  h.step(3);
  const std::string id2 = h.request("id");
  EXPECT_NE(id1, id2);
  EXPECT_EQ(id1.substr(0, id1.find(" boot=")), id2.substr(0, id2.find(" boot=")));
  EXPECT_EQ("ok get square.duty=0.5", h.request("get square.duty"));
  int boots = 0;
  for (const auto& e : h.events) boots += starts(e, "! boot ") ? 1 : 0;
  EXPECT_EQ(2, boots);
  EXPECT_EQ(1u, h.due.resets());
}

TEST(Firmware, ResetReplyIsNotLostOnASlowLink) {
  Harness h;
  h.due.board().set_link(3, true);  // 3 bytes per tick: the reply takes several ticks to leave
  h.step(200);
  EXPECT_EQ("ok reset", h.request("reset", 100));
  h.step(100);
  ASSERT_EQ(1u, h.due.resets());
  ASSERT_GE(h.events.size(), 2u);
  EXPECT_EQ(0u, h.events.back().find("! boot "));
}

TEST(Firmware, ModeChangeRestartsTheDelayLine) {
  Harness h;
  meeso_test::DipoleSource src;
  h.due.sensor().set_field_source(&src);
  h.step(50);
  ASSERT_EQ("ok delay samples=200 amplitude_v=3", h.request("delay samples=200"));
  h.step(1500);
  int high = 0;
  for (int i = 0; i < 1000; ++i) {
    h.step();
    high += h.due.v_out() > 1.5 ? 1 : 0;
  }
  EXPECT_GT(high, 300);  // about half of a turn high
  EXPECT_LT(high, 700);
  ASSERT_EQ("ok dc voltage_v=0", h.request("dc 0"));
  ASSERT_TRUE(starts(h.request("delay"), "ok delay"));
  for (int i = 0; i < 150; ++i) {
    h.step();
    ASSERT_LE(fabs(h.due.v_out()), kLsbV) << "a fresh delay line outputs 0 V for k ticks; tick " << i;
  }
}

TEST(Firmware, RandomConfigurationCommandsNeverExceedThreeVolts) {
  Harness h(11);
  meeso_test::DipoleSource src;
  h.due.sensor().set_field_source(&src);
  Rng rng(99);
  const char* modes[] = {"off", "dc", "sine", "square", "delay"};
  double worst = 0.0;
  for (int cmd = 0; cmd < 3000; ++cmd) {
    std::string line;
    const size_t kind = rng.below(6);
    if (kind < 3) {
      const meeso::ParamDesc* pd = meeso::param_at(rng.below(meeso::param_count()));
      // Another sensor address NAKs for the rest of the run: 0 V, nothing left to test.
      if (strcmp(pd->name, "sensor.address") == 0) pd = meeso::param_at(0);
      const meeso::ParamDesc& d = *pd;
      const double span = static_cast<double>(d.max) - static_cast<double>(d.min);
      double v = rng.uniform(d.min - 0.2 * span - 1.0, d.max + 0.2 * span + 1.0);
      char buf[48];
      if (d.type == meeso::ParamType::kFloat) {
        snprintf(buf, sizeof buf, "%.6g", v);
      } else {
        snprintf(buf, sizeof buf, "%d", static_cast<int>(floor(v)));
      }
      line = std::string("set ") + d.name + " " + buf;
    } else if (kind == 3) {
      char buf[96];
      snprintf(buf, sizeof buf, "%s amplitude_v=%.3f phase_deg=%.1f", modes[rng.below(5)], rng.uniform(-1, 4),
               rng.uniform(-400, 400));
      line = buf;
    } else if (kind == 4) {
      // Steep, inverted or offset output calibrations: the clamp must hold for all.
      // Point A low, point B high, swapped half the time (inverted stage); the
      // volts range wide enough that some miss 0 V and are refused.
      char buf[96];
      const bool inverted = rng.below(2) != 0;
      const unsigned lo = static_cast<unsigned>(rng.below(1500));
      const unsigned hi = 2595u + static_cast<unsigned>(rng.below(1501));
      const double v_lo = rng.uniform(-20, 1);
      const double v_hi = rng.uniform(-1, 20);
      snprintf(buf, sizeof buf, "outcal %u %.3f %u %.3f", lo, inverted ? v_hi : v_lo, hi, inverted ? v_lo : v_hi);
      line = buf;
    } else {
      char buf[64];
      snprintf(buf, sizeof buf, "dc %.4f", rng.uniform(-3.2, 3.2));
      line = buf;
    }
    h.send(line);
    const int ticks = 1 + static_cast<int>(rng.below(4));
    for (int t = 0; t < ticks; ++t) {
      const uint16_t next = h.due.fw().next_dac_code();
      h.step();
      ASSERT_EQ(next, h.due.dac_code()) << "the DAC takes the code computed in the previous tick";
      // Judge each code under the calibration it was computed with (a new
      // calibration describes the same physical chain; it does not re-map
      // codes already written).
      const uint16_t code = h.due.fw().next_dac_code();
      const double v = fabs(h.due.fw().v_out_for(code));
      if (v > worst) worst = v;
      ASSERT_LE(v, 3.0) << "after `" << line << "` code " << code;
      ASSERT_LE(fabs(h.due.fw().v_cmd_v()), 3.0f);
    }
  }
  EXPECT_GT(worst, 2.0);  // the test did drive the output hard
  size_t ok = 0;
  for (const auto& r : h.replies) ok += starts(r, "ok ") ? 1 : 0;
  EXPECT_GT(ok, 600u) << "enough commands were accepted to matter";
  EXPECT_GT(h.replies.size() - ok, 600u) << "and enough rejected";
  EXPECT_EQ(0, h.bad_crc_lines);
}

}  // namespace
