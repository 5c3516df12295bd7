// The telemetry ring and the frame format (docs/protocol.md, Telemetry).
#include <gtest/gtest.h>

#include <string>

#include "protocol.h"
#include "telemetry.h"

namespace {

using namespace meeso;

TickSnapshot snap(uint32_t tick) {
  TickSnapshot s;
  s.seq = 12345;  // overwritten by the queue
  s.tick = tick;
  s.bx_ut = -812.44f;
  s.by_ut = 1033.9f;
  s.theta_rad = 4.71239f;
  s.freq_hz = 1.0f;
  s.lock = 2;
  s.mode = 3;
  s.v_cmd_v = 3.0f;
  s.dac_code = 4095;
  s.faults = 0;
  s.tick_us = 41;
  return s;
}

TEST(Telemetry, FrameFormatMatchesTheDocExample) {
  TickSnapshot s = snap(40211);
  s.seq = 1523;
  char buf[128];
  TextWriter w(buf, sizeof buf);
  format_telemetry(s, w);
  // docs/protocol.md: "T 1523 40211 -812.4 1033.9 4.7124 1.000 2 3.0000 4095 0 41"
  EXPECT_EQ(std::string("T 1523 40211 -812.4 1033.9 4.7124 1.000 2 3.0000 4095 0 41"), std::string(w.data()));
  finish_line(w);
  EXPECT_LE(w.size(), kTelemetryFrameBytes);
}

TEST(Telemetry, WorstCaseFrameFitsTheBudget) {
  TickSnapshot s = snap(4294967295u);
  s.seq = 4294967295u;
  s.bx_ut = -49999.9f;
  s.by_ut = -49999.9f;
  s.theta_rad = 6.2831f;
  s.freq_hz = -999.999f;
  s.v_cmd_v = -3.0f;
  s.faults = 0x7F;
  s.tick_us = 4294967295u;
  char buf[128];
  TextWriter w(buf, sizeof buf);
  format_telemetry(s, w);
  finish_line(w);
  EXPECT_FALSE(w.overflow());
  EXPECT_LE(w.size(), 96u) << w.data();  // firmware.cpp formats frames into 96 bytes
}

TEST(Telemetry, SeqCountsFramesAndQueueDrops) {
  TelemetryQueue q;
  for (uint32_t i = 0; i < TelemetryQueue::kDepth + 5; ++i) q.push(snap(i));
  EXPECT_EQ(5u, q.drops());
  EXPECT_EQ(TelemetryQueue::kDepth + 5, q.generated());
  TickSnapshot out;
  for (uint32_t i = 0; i < TelemetryQueue::kDepth; ++i) {
    ASSERT_TRUE(q.pop(&out));
    EXPECT_EQ(i, out.seq);
    EXPECT_EQ(i, out.tick);
  }
  EXPECT_FALSE(q.pop(&out));
  q.push(snap(100));
  ASSERT_TRUE(q.pop(&out));
  EXPECT_EQ(TelemetryQueue::kDepth + 5, out.seq);  // the gap shows the 5 drops
  q.count_link_drop();
  EXPECT_EQ(6u, q.drops());
}

TEST(Telemetry, WrapsAroundManyTimes) {
  TelemetryQueue q;
  TickSnapshot out;
  for (uint32_t i = 0; i < 1000; ++i) {
    q.push(snap(i));
    if (i % 3 == 0) q.push(snap(i));
    while (q.pop(&out)) {
    }
  }
  EXPECT_EQ(0u, q.drops());
  EXPECT_EQ(1334u, q.generated());
}

}  // namespace
