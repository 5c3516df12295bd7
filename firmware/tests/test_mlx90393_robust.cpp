// Failure paths at random: corrupted answers, flapping faults, and
// determinism of the driver + emulator pair.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "firmware.h"
#include "mlx90393_regs.h"
#include "test_mlx90393_rig.h"

namespace meeso {
namespace {

using testing_mlx::Rig;
using testing_mlx::RotatingField;

// Tiny LCG for the test's own choices (independent of the emulator's PRNG).
struct Lcg {
  uint32_t s;
  uint32_t next() {
    s = s * 1664525u + 1013904223u;
    return s >> 8;
  }
};

TEST(MlxRobust, RandomlyCorruptedAnswersNeverBreakTheDriver) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    Rig r(seed);
    RotatingField field(3000.0, 1.0);
    r.emul.set_field_source(&field);
    Lcg lcg{seed};
    bool corrupt = true;
    r.filter.mutate = [&lcg, &corrupt](uint8_t, uint8_t* rx, uint8_t n) {
      if (!corrupt || lcg.next() % 8 != 0) return;
      rx[lcg.next() % n] = static_cast<uint8_t>(lcg.next());  // one random byte
    };
    const float fs_ut = 32767.0f * r.drv.lsb_xy_ut();
    int faulted_ticks = 0;
    for (int i = 0; i < 3000; ++i) {
      const bool got = r.tick();
      faulted_ticks += r.drv.faults() != 0;
      ASSERT_EQ(r.drv.faults() & ~kSensorFaultMask, 0u);
      if (got) {
        ASSERT_LE(std::fabs(r.last.bx_ut), fs_ut);
        ASSERT_LE(std::fabs(r.last.by_ut), fs_ut);
        ASSERT_LE(r.last.t_us, r.last_step_us);
      }
    }
    EXPECT_LE(r.max_transfers_per_step, 4u);
    EXPECT_GT(faulted_ticks, 0);  // the corruption did bite
    EXPECT_GT(r.drv.errors() + r.drv.not_ready(), 0u);
    // Clean answers again: healthy within one retry period plus an init.
    corrupt = false;
    EXPECT_GT(r.ticks_to_healthy_sample(120), 0) << "seed " << seed;
    EXPECT_TRUE(r.drv.streaming());
  }
}

TEST(MlxRobust, FlappingUnplugAlwaysRecovers) {
  Rig r;
  Lcg lcg{42};
  for (int round = 0; round < 30; ++round) {
    apply_native_fault(r.bus, r.emul, static_cast<int>(EmulFault::kUnplug), true);
    const int down = 1 + static_cast<int>(lcg.next() % 120);
    r.tick();
    EXPECT_EQ(r.drv.faults(), kFaultSensorNak) << round;  // seen in the first step
    for (int i = 1; i < down; ++i) r.tick();
    apply_native_fault(r.bus, r.emul, static_cast<int>(EmulFault::kUnplug), false);
    ASSERT_GT(r.ticks_to_healthy_sample(120), 0) << round;
    const int up = static_cast<int>(lcg.next() % 30);
    for (int i = 0; i < up; ++i) r.tick();
  }
  EXPECT_GE(r.drv.reinits(), 31u);
}

TEST(MlxRobust, SameSeedSameSamples) {
  auto run = [](uint64_t seed, std::vector<int32_t>* out) {
    Rig r(seed);
    RotatingField field(2000.0, 2.0);
    r.emul.set_field_source(&field);
    r.emul.set_noise_ut(2.0f);
    for (int i = 0; i < 500; ++i) {
      if (r.tick()) {
        out->push_back(r.last.raw_x);
        out->push_back(r.last.raw_y);
        out->push_back(static_cast<int32_t>(r.last.t_us));
      }
    }
  };
  std::vector<int32_t> a, b, c;
  run(5, &a);
  run(5, &b);
  run(6, &c);
  ASSERT_GT(a.size(), 600u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

}  // namespace
}  // namespace meeso
