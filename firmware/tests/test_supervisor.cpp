// Supervisor: energise decisions and fault bookkeeping, tick by tick.
#include <gtest/gtest.h>

#include <cstdint>

#include "config.h"
#include "firmware_types.h"
#include "supervisor.h"

namespace meeso {
namespace {

Config cfg_mode(Mode m, uint16_t host_timeout_ms = 0) {
  Config c = {};
  c.mode = m;
  c.sup.stale_limit_ms = 20;
  c.sup.host_timeout_ms = host_timeout_ms;
  return c;
}

TEST(Supervisor, BootsDeEnergisedWithNoFaults) {
  Supervisor s;
  EXPECT_FALSE(s.energised());
  EXPECT_EQ(s.active(), 0u);
  EXPECT_EQ(s.latched(), 0u);
  EXPECT_EQ(s.overruns(), 0u);
  EXPECT_FALSE(s.step(cfg_mode(Mode::kOff), 0, 1000, 0, false));  // OFF never energises
}

TEST(Supervisor, EveryActiveModeEnergisesWhenHealthy) {
  const Mode modes[] = {Mode::kDc, Mode::kSine, Mode::kSquare, Mode::kDelay};
  for (Mode m : modes) {
    Supervisor s;
    EXPECT_TRUE(s.step(cfg_mode(m), 0, 1000, 0, false));
  }
}

TEST(Supervisor, EachSensorFaultDeEnergisesInTheSameStepAndLatches) {
  const uint32_t bits[] = {kFaultSensorNak, kFaultSensorTimeout, kFaultSensorStale,
                           kFaultSensorWrongId, kFaultSensorError};
  for (uint32_t b : bits) {
    Supervisor s;
    Config c = cfg_mode(Mode::kDc);
    ASSERT_TRUE(s.step(c, 0, 1000, 0, false));
    EXPECT_FALSE(s.step(c, b, 2000, 0, false)) << b;
    EXPECT_EQ(s.active(), b);
    EXPECT_EQ(s.latched(), b);
    EXPECT_EQ(s.raised(), b);
    // Still active a step later: raised() names only faults new in this step.
    EXPECT_FALSE(s.step(c, b, 2500, 0, false)) << b;
    EXPECT_EQ(s.raised(), 0u) << b;
    EXPECT_EQ(s.cleared(), 0u) << b;
    // Healthy again: output resumes, mode untouched, latch stays until clear.
    EXPECT_TRUE(s.step(c, 0, 3000, 0, false));
    EXPECT_EQ(s.active(), 0u);
    EXPECT_EQ(s.cleared(), b);
    EXPECT_EQ(s.latched(), b);
    s.clear_latched();
    EXPECT_EQ(s.latched(), 0u);
  }
}

TEST(Supervisor, ClearKeepsStillActiveFaultsLatched) {
  Supervisor s;
  Config c = cfg_mode(Mode::kSine);
  s.step(c, kFaultSensorNak | kFaultSensorStale, 1000, 0, false);
  s.step(c, kFaultSensorNak, 2000, 0, false);
  EXPECT_EQ(s.latched(), kFaultSensorNak | kFaultSensorStale);
  s.clear_latched();
  EXPECT_EQ(s.latched(), kFaultSensorNak);
}

TEST(Supervisor, NonSensorBitsInTheSensorWordAreIgnored) {
  Supervisor s;
  EXPECT_TRUE(s.step(cfg_mode(Mode::kDc), kFaultHostTimeout | kFaultTickOverrun | 0x80000000u, 1000, 0,
                     false));
  EXPECT_EQ(s.active(), 0u);
}

TEST(Supervisor, HostTimeout) {
  Supervisor s;
  Config c = cfg_mode(Mode::kSquare, 100);
  const uint64_t t0 = 7000000000ull;
  EXPECT_TRUE(s.step(c, 0, t0 + 100000, t0, false));  // exactly the timeout: still fine
  EXPECT_FALSE(s.host_timed_out());
  EXPECT_FALSE(s.step(c, 0, t0 + 100001, t0, false));
  EXPECT_TRUE(s.host_timed_out());
  EXPECT_EQ(s.active(), static_cast<uint32_t>(kFaultHostTimeout));
  EXPECT_EQ(s.raised(), static_cast<uint32_t>(kFaultHostTimeout));
  // Host speaks again: the bit clears (the composition has set OFF meanwhile).
  EXPECT_TRUE(s.step(c, 0, t0 + 200000, t0 + 199000, false));
  EXPECT_FALSE(s.host_timed_out());
  EXPECT_EQ(s.latched(), static_cast<uint32_t>(kFaultHostTimeout));
  // A host time after now (set later in the same tick) is not a timeout.
  EXPECT_TRUE(s.step(c, 0, t0, t0 + 5000, false));
}

TEST(Supervisor, HostTimeoutZeroIsOff) {
  Supervisor s;
  EXPECT_TRUE(s.step(cfg_mode(Mode::kDc, 0), 0, 1ull << 40, 0, false));
  EXPECT_EQ(s.active(), 0u);
}

TEST(Supervisor, OverrunsAreCountedAndReportedButDoNotCutTheOutput) {
  Supervisor s;
  Config c = cfg_mode(Mode::kDc);
  EXPECT_TRUE(s.step(c, 0, 1000, 0, true));
  EXPECT_TRUE(s.step(c, 0, 2000, 0, true));
  EXPECT_EQ(s.overruns(), 2u);
  EXPECT_EQ(s.active(), static_cast<uint32_t>(kFaultTickOverrun));
  EXPECT_TRUE(s.step(c, 0, 3000, 0, false));
  EXPECT_EQ(s.active(), 0u);
  EXPECT_EQ(s.latched(), static_cast<uint32_t>(kFaultTickOverrun));
  EXPECT_EQ(s.overruns(), 2u);
  s.reset();
  EXPECT_EQ(s.overruns(), 0u);
  EXPECT_EQ(s.latched(), 0u);
}

}  // namespace
}  // namespace meeso
