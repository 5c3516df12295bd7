// The firmware's side of the contract (contract_gen.h, generated from
// firmware/contract/contract.toml): the table's defaults are what the firmware
// boots with, every `param <i>` reply fits a device line with the longest id,
// and the names the protocol prints are the documented ones (oracles written
// out here, from docs/protocol.md, not read from the contract).
#include <gtest/gtest.h>

#include <string.h>

#include <string>

#include "firmware_types.h"
#include "mlx90393_driver.h"
#include "output_stage.h"
#include "params.h"
#include "protocol.h"

namespace {

using namespace meeso;

class BootTarget : public CommandTarget {
 public:
  BootTarget() : cfg(config_defaults()) {}
  const Config& accepted_config() const override { return cfg; }
  bool change_pending() const override { return false; }
  void post_change(const Config& c, bool) override { cfg = c; }
  void status(StatusView* out) const override { memset(out, 0, sizeof *out); }
  uint32_t boot_id() const override { return 1u; }
  const char* port_name() const override { return "pipe"; }
  uint32_t link_bytes_per_s() const override { return 10000000u; }
  void reset_after_reply() override {}
  Config cfg;
};

std::string reply(BootTarget& t, const std::string& line) {
  char buf[kMaxReplyLen + 1];
  TextWriter w(buf, sizeof buf);
  handle_line(t, line.data(), line.size(), w);
  return std::string(w.data(), w.size());
}

// The `param` reply for a name, from " name=" on.
std::string param_reply(BootTarget& t, const char* name) {
  const int i = param_find(name, strlen(name));
  EXPECT_GE(i, 0) << name;
  const std::string r = reply(t, "param " + std::to_string(i));
  const size_t at = r.find(" name=");
  return at == std::string::npos ? r : r.substr(at);
}

TEST(Contract, EveryDefaultIsWhatTheFirmwareBootsWith) {
  const Config c = config_defaults();
  for (size_t i = 0; i < param_count(); ++i) {
    const ParamDesc& d = *param_at(i);
    EXPECT_EQ(d.def, param_get_float(c, d)) << d.name;
    EXPECT_TRUE(d.def >= d.min && d.def <= d.max) << d.name;
    EXPECT_TRUE(d.meaning != NULL && strlen(d.meaning) > 0) << d.name;
  }
  EXPECT_EQ(ConfigIssue::kNone, config_check(c));
}

TEST(Contract, PartsStartFromTheTableDefaults) {
  // The driver and the output stage have no defaults of their own.
  const Config c = config_defaults();
  Mlx90393Driver driver;
  Mlx90393Driver::Plan plan;
  ASSERT_TRUE(Mlx90393Driver::plan(c.sensor, &plan));
  EXPECT_EQ(plan.gain_sel, driver.gain_sel());
  EXPECT_EQ(plan.res, driver.res());
  EXPECT_EQ(plan.period_ticks, driver.sample_period_ticks());
  EXPECT_EQ(plan.half_axis_us, driver.half_axis_us());
  EXPECT_EQ(plan.xy_time_us, driver.xy_time_us());
  EXPECT_EQ(1718u, driver.xy_time_us());  // OSR 0 / DIG_FILT 2 (datasheet formula)
  OutputStage boot;
  OutputStage configured;
  configured.configure(c.out);
  EXPECT_EQ(configured.zero_code(), boot.zero_code());
  EXPECT_EQ(configured.min_code(), boot.min_code());
  EXPECT_EQ(configured.max_code(), boot.max_code());
}

TEST(Contract, EveryParamReplyFitsWithTheLongestId) {
  BootTarget t;
  for (size_t i = 0; i < param_count(); ++i) {
    const std::string r = reply(t, "@abcdefgh param " + std::to_string(i));
    EXPECT_EQ(0u, r.find("@abcdefgh ok param index=")) << r;
    EXPECT_LE(r.size(), kMaxReplyLen) << r;
    EXPECT_NE(std::string::npos, r.find(" default=")) << r;
    EXPECT_NE(std::string::npos, r.find(" meaning=")) << r;
  }
}

TEST(Contract, NamesAreTheDocumentedOnes) {
  EXPECT_STREQ("E_UNKNOWN", error_name(ErrorCode::kUnknown));
  EXPECT_STREQ("E_BUSY", error_name(ErrorCode::kBusy));
  EXPECT_STREQ("E_TOOLONG", error_name(ErrorCode::kTooLong));
  EXPECT_STREQ("E_READONLY", error_name(ErrorCode::kReadonly));
  EXPECT_EQ(4, static_cast<int>(ErrorCode::kBusy));
  EXPECT_EQ(0x1Fu, kSensorFaultMask);
  EXPECT_EQ(0x40u, static_cast<uint32_t>(kFaultTickOverrun));
  EXPECT_EQ(1000u, kTickUs);
  EXPECT_EQ(2000u, kDelayMaxSamples);
  BootTarget t;
  // By name, not index: a parameter added to the contract shifts the indices.
  EXPECT_EQ(0u, param_reply(t, "mode").find(" name=mode type=e unit=- min=0 max=4 value=off default=off ro=0 "));
  EXPECT_EQ(0u, param_reply(t, "delay.axis").find(" name=delay.axis type=e unit=- min=0 max=1 value=y default=y ro=0 "));
  EXPECT_EQ(0u, param_reply(t, "out.cal_code_a").find(" name=out.cal_code_a type=i unit=code min=0 max=4095 "
                                                       "value=0 default=0 ro=1 meaning="));
  EXPECT_EQ(0u, reply(t, "sine").find("ok sine amplitude_v=3 phase_deg=0 offset_v=0*"));
  EXPECT_EQ(0u, reply(t, "delay").find("ok delay samples=250 amplitude_v=3*"));
}

}  // namespace
