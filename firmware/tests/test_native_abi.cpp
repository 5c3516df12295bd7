// The C ABI end to end: libmeeso_native.so is loaded with dlopen (from the
// test binary's directory, where CMake builds it), so this also checks that
// every symbol of meeso_native.h is exported.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <limits.h>
#include <math.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "meeso_native.h"

namespace {

// Every exported function, once: the struct's members and the dlsym loop both
// expand this list.
#define MEESO_NATIVE_FUNCTIONS(MEESO_FN) \
  MEESO_FN(meeso_native_abi_version) \
  MEESO_FN(meeso_native_create) \
  MEESO_FN(meeso_native_destroy) \
  MEESO_FN(meeso_native_reset) \
  MEESO_FN(meeso_native_set_field_ut) \
  MEESO_FN(meeso_native_set_noise_ut) \
  MEESO_FN(meeso_native_step) \
  MEESO_FN(meeso_native_service) \
  MEESO_FN(meeso_native_run) \
  MEESO_FN(meeso_native_dac_code) \
  MEESO_FN(meeso_native_v_cmd) \
  MEESO_FN(meeso_native_v_out) \
  MEESO_FN(meeso_native_rx_write) \
  MEESO_FN(meeso_native_rx_space) \
  MEESO_FN(meeso_native_tx_read) \
  MEESO_FN(meeso_native_set_link) \
  MEESO_FN(meeso_native_inject_fault) \
  MEESO_FN(meeso_native_get_state)

struct Api {
  void* lib = nullptr;
#define MEESO_FN(name) decltype(&::name) name = nullptr;
  MEESO_NATIVE_FUNCTIONS(MEESO_FN)
#undef MEESO_FN
};

std::string exe_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<size_t>(n));
  return p.substr(0, p.rfind('/'));
}

const Api& api() {
  static Api a;
  static bool loaded = false;
  if (loaded) return a;
  loaded = true;
  const std::string path = exe_dir() + "/libmeeso_native.so";
  a.lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!a.lib) {
    ADD_FAILURE() << "cannot load " << path << ": " << dlerror() << " (build the meeso_native target)";
    return a;
  }
#define MEESO_FN(name)                                                            \
  a.name = reinterpret_cast<decltype(a.name)>(dlsym(a.lib, #name));             \
  if (!a.name) ADD_FAILURE() << #name " is not exported from libmeeso_native.so";
  MEESO_NATIVE_FUNCTIONS(MEESO_FN)
#undef MEESO_FN
  return a;
}

class NativeAbi : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(nullptr, api().meeso_native_get_state) << "library not loaded";
    fw = api().meeso_native_create(42);
    ASSERT_NE(nullptr, fw);
  }
  void TearDown() override {
    if (fw) api().meeso_native_destroy(fw);
  }
  std::string read_all() {
    std::string out;
    uint8_t buf[1024];
    size_t n;
    while ((n = api().meeso_native_tx_read(fw, buf, sizeof buf)) > 0) out.append(reinterpret_cast<char*>(buf), n);
    return out;
  }
  std::string ask(const std::string& line) {
    const std::string l = line + "\n";
    EXPECT_EQ(l.size(), api().meeso_native_rx_write(fw, reinterpret_cast<const uint8_t*>(l.data()), l.size()));
    // Tick 1: service() reads the line and posts it; tick 2 adopts it and
    // computes the code; the edge of tick 3 puts it on the DAC.
    api().meeso_native_step(fw, 3);
    return read_all();
  }
  meeso_native* fw = nullptr;
};

TEST_F(NativeAbi, VersionAndBootState) {
  EXPECT_EQ(MEESO_NATIVE_ABI_VERSION, api().meeso_native_abi_version());
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0u, s.tick);
  EXPECT_EQ(0, s.mode);
  EXPECT_LE(fabs(api().meeso_native_v_out(fw)), 6.0 / 4095.0);
  api().meeso_native_step(fw, 10);
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(10u, s.tick);
  EXPECT_EQ(10000u, s.t_us);
  const std::string out = read_all();
  EXPECT_EQ(0u, out.find("! boot proto=1 ")) << out;
}

TEST_F(NativeAbi, CommandsThroughTheBytePipe) {
  api().meeso_native_step(fw, 2);
  read_all();
  const std::string r = ask("@1 dc 2.5");
  EXPECT_EQ(0u, r.find("@1 ok dc voltage_v=2.5*")) << r;
  EXPECT_EQ("\r\n", r.substr(r.size() - 2));
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(1, s.mode);
  EXPECT_NEAR(2.5, api().meeso_native_v_out(fw), 6.0 / 4095.0);
  EXPECT_NEAR(2.5, api().meeso_native_v_cmd(fw), 6.0 / 4095.0);
  EXPECT_EQ(s.dac_code, api().meeso_native_dac_code(fw));
}

TEST_F(NativeAbi, ServiceAnswersWithoutAdvancingTime) {
  api().meeso_native_step(fw, 2);
  read_all();
  const char* l = "ping\n";
  api().meeso_native_rx_write(fw, reinterpret_cast<const uint8_t*>(l), 5);
  api().meeso_native_service(fw);
  const std::string r = read_all();
  EXPECT_EQ(0u, r.find("ok ping tick=2*")) << r;
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(2u, s.tick);
}

TEST_F(NativeAbi, RunRecordsCodesAndVolts) {
  ask("dc -1");
  const uint32_t n = 50;
  std::vector<float> field(3 * n, 0.0f);
  for (uint32_t i = 0; i < n; ++i) field[3 * i] = 500.0f + static_cast<float>(i);
  std::vector<uint16_t> codes(n, 0);
  std::vector<float> volts(n, 99.0f);
  api().meeso_native_run(fw, n, field.data(), codes.data(), volts.data());
  for (uint32_t i = 0; i < n; ++i) {
    EXPECT_NEAR(-1.0, volts[i], 6.0 / 4095.0);
    EXPECT_EQ(codes[n - 1], codes[i]);
  }
  api().meeso_native_run(fw, 5, nullptr, nullptr, nullptr);  // NULLs allowed
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_NEAR(549.0, s.bx_ut, 30.0);  // the emulated sensor saw the field (noise ~1 uT)
}

TEST_F(NativeAbi, FaultInjectionAndReset) {
  api().meeso_native_step(fw, 100);
  ask("dc 2");
  api().meeso_native_inject_fault(fw, MEESO_FAULT_NAK, 1);
  api().meeso_native_step(fw, 2);
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_NE(0u, s.faults_active & 0x1Fu);
  EXPECT_LE(fabs(api().meeso_native_v_out(fw)), 6.0 / 4095.0);
  api().meeso_native_inject_fault(fw, MEESO_FAULT_NAK, 0);
  api().meeso_native_step(fw, 300);
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0u, s.faults_active);
  EXPECT_NE(0u, s.faults_latched);
  EXPECT_NEAR(2.0, api().meeso_native_v_out(fw), 6.0 / 4095.0);
  read_all();
  api().meeso_native_reset(fw);
  api().meeso_native_step(fw, 2);
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0, s.mode);
  EXPECT_EQ(0u, s.faults_latched);
  EXPECT_EQ(0u, read_all().find("! boot "));
}

TEST_F(NativeAbi, LinkModelDropsTelemetryWhenTheHostStopsReading) {
  ask("stream 1000");
  api().meeso_native_set_link(fw, 0, 0);
  api().meeso_native_step(fw, 200);
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_GT(s.tele_drops, 150u);
  api().meeso_native_set_link(fw, 0, 1);
  const std::string out = read_all();
  EXPECT_GT(out.size(), 0u);  // what fitted in the device FIFO arrives later
}

TEST_F(NativeAbi, RxOverflowIsCounted) {
  std::vector<uint8_t> junk(1000, 'x');
  const size_t took = api().meeso_native_rx_write(fw, junk.data(), junk.size());
  EXPECT_LT(took, junk.size());
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(junk.size() - took, s.rx_drops);
}

TEST_F(NativeAbi, RxSpaceIsWhatTheBufferTakesAndBeyondItBytesAreDropped) {
  EXPECT_EQ(256u, api().meeso_native_rx_space(fw));  // Firmware::kRxBufferBytes, empty at boot
  std::vector<uint8_t> junk(100, 'x');
  EXPECT_EQ(100u, api().meeso_native_rx_write(fw, junk.data(), junk.size()));
  EXPECT_EQ(156u, api().meeso_native_rx_space(fw));
  junk.assign(156, 'y');
  EXPECT_EQ(156u, api().meeso_native_rx_write(fw, junk.data(), junk.size()));
  EXPECT_EQ(0u, api().meeso_native_rx_space(fw));
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0u, s.rx_drops) << "writing exactly the space loses nothing";
  junk.assign(7, 'z');
  EXPECT_EQ(0u, api().meeso_native_rx_write(fw, junk.data(), junk.size()));
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(7u, s.rx_drops) << "each byte beyond the space is lost and counted";
  api().meeso_native_service(fw);  // the line reader takes bytes out: room again
  EXPECT_GT(api().meeso_native_rx_space(fw), 0u);
}

TEST_F(NativeAbi, AFloodWrittenWithinTheSpaceLosesNothing) {
  std::string flood;
  for (int i = 0; i < 400; ++i) flood += "@" + std::to_string(i) + " ping\n";
  size_t sent = 0;
  std::string out;
  for (int pass = 0; pass < 20000 && sent < flood.size(); ++pass) {
    size_t n = api().meeso_native_rx_space(fw);
    if (n > flood.size() - sent) n = flood.size() - sent;
    EXPECT_EQ(n, api().meeso_native_rx_write(fw, reinterpret_cast<const uint8_t*>(flood.data()) + sent, n));
    sent += n;
    api().meeso_native_service(fw);
    out += read_all();
  }
  for (int i = 0; i < 400; ++i) {
    api().meeso_native_service(fw);
    out += read_all();
  }
  ASSERT_EQ(flood.size(), sent);
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0u, s.rx_drops);
  size_t replies = 0;
  for (size_t at = out.find(" ok ping "); at != std::string::npos; at = out.find(" ok ping ", at + 1)) ++replies;
  EXPECT_EQ(400u, replies);
}

TEST_F(NativeAbi, AmpEnableLineFollowsTheOutput) {
  meeso_native_state s;
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0, s.amp_enabled) << "off at boot, before the first tick";
  api().meeso_native_step(fw, 100);
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0, s.amp_enabled) << "off while the mode is OFF";
  ask("dc 2");
  api().meeso_native_step(fw, 5);
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(1, s.amp_enabled) << "on in an energised mode";
  api().meeso_native_inject_fault(fw, MEESO_FAULT_UNPLUG, 1);
  api().meeso_native_step(fw, 2);
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0, s.amp_enabled) << "off within 2 ticks of a sensor unplug";
  EXPECT_NE(0u, s.faults_active & 0x1Fu);
  for (int i = 0; i < 50; ++i) {
    api().meeso_native_step(fw, 1);
    api().meeso_native_get_state(fw, &s);
    ASSERT_EQ(0, s.amp_enabled) << "stays off while the sensor is gone; tick " << i;
  }
  api().meeso_native_inject_fault(fw, MEESO_FAULT_UNPLUG, 0);
  api().meeso_native_step(fw, 300);
  api().meeso_native_get_state(fw, &s);
  EXPECT_EQ(0u, s.faults_active);
  EXPECT_EQ(1, s.amp_enabled) << "back on once the sensor recovered";
  ask("off");
  for (int i = 0; i < 50; ++i) {
    api().meeso_native_step(fw, 1);
    api().meeso_native_get_state(fw, &s);
    ASSERT_EQ(0, s.amp_enabled) << "off during OFF; tick " << i;
  }
}

TEST_F(NativeAbi, SameSeedSameBytesAndCodes) {
  meeso_native* other = api().meeso_native_create(42);
  ASSERT_NE(nullptr, other);
  const uint32_t n = 2000;
  std::vector<float> field(3 * n);
  for (uint32_t i = 0; i < n; ++i) {
    const double th = 2.0 * M_PI * i / 1000.0;
    field[3 * i] = static_cast<float>(1000.0 * cos(th));
    field[3 * i + 1] = static_cast<float>(1000.0 * sin(th));
    field[3 * i + 2] = 0.0f;
  }
  const char* cmd = "square\nstream 100\n";
  for (meeso_native* f : {fw, other}) api().meeso_native_rx_write(f, reinterpret_cast<const uint8_t*>(cmd), 18);
  std::vector<uint16_t> a(n), b(n);
  api().meeso_native_run(fw, n, field.data(), a.data(), nullptr);
  api().meeso_native_run(other, n, field.data(), b.data(), nullptr);
  EXPECT_EQ(a, b);
  std::string ta = read_all();
  std::string tb;
  uint8_t buf[1024];
  size_t k;
  while ((k = api().meeso_native_tx_read(other, buf, sizeof buf)) > 0) tb.append(reinterpret_cast<char*>(buf), k);
  EXPECT_EQ(ta, tb);
  EXPECT_GT(ta.size(), 1000u);
  api().meeso_native_destroy(other);
}

TEST_F(NativeAbi, NullHandlesAreHarmless) {
  api().meeso_native_step(nullptr, 5);
  api().meeso_native_service(nullptr);
  api().meeso_native_get_state(nullptr, nullptr);
  EXPECT_EQ(0u, api().meeso_native_tx_read(nullptr, nullptr, 10));
  EXPECT_EQ(0u, api().meeso_native_rx_write(nullptr, nullptr, 10));
  EXPECT_EQ(0u, api().meeso_native_rx_space(nullptr));
  api().meeso_native_destroy(nullptr);
}

}  // namespace
