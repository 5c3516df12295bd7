// The TABLE law through the protocol on a whole virtual Due: upload, coded
// errors that change nothing, readback, the CRC in status and id, and the
// running output never showing a half-written or refused table.
#include <gtest/gtest.h>

#include <math.h>
#include <stdio.h>

#include <string>
#include <vector>

#include "vdue_harness.h"

namespace {

using meeso_test::Harness;

// v_cmd_v is the volts of the DAC code sent: within half a code (6 V / 4095 / 2) of the law.
const double kHalfCodeV = 0.00075;

bool starts(const std::string& s, const char* p) { return s.compare(0, strlen(p), p) == 0; }

// CRC-16/CCITT-FALSE over the point count and the little-endian int16 points,
// written out here from docs/protocol.md rather than taken from table_store.
std::string crc_hex(const std::vector<int>& mv) {
  std::vector<uint8_t> bytes;
  bytes.push_back(static_cast<uint8_t>(mv.size()));
  for (int v : mv) {
    const uint16_t u = static_cast<uint16_t>(static_cast<int16_t>(v));
    bytes.push_back(static_cast<uint8_t>(u & 0xff));
    bytes.push_back(static_cast<uint8_t>(u >> 8));
  }
  uint16_t crc = 0xFFFF;
  for (uint8_t b : bytes) {
    crc = static_cast<uint16_t>(crc ^ (b << 8));
    for (int k = 0; k < 8; ++k) crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021) : static_cast<uint16_t>(crc << 1);
  }
  char buf[8];
  snprintf(buf, sizeof buf, "%04X", crc);
  return buf;
}

std::string put_line(size_t index, const std::vector<int>& mv, size_t n) {
  std::string s = "table put " + std::to_string(index);
  for (size_t k = index; k < index + n; ++k) s += " " + std::to_string(mv[k]);
  return s;
}

void upload(Harness& h, const std::vector<int>& mv) {
  ASSERT_EQ("ok table begin points=" + std::to_string(mv.size()),
            h.request("table begin " + std::to_string(mv.size())));
  for (size_t i = 0; i < mv.size(); i += 12) {
    const size_t n = mv.size() - i < 12 ? mv.size() - i : 12;
    ASSERT_TRUE(starts(h.request(put_line(i, mv, n)), "ok table put ")) << i;
  }
  ASSERT_EQ("ok table commit points=" + std::to_string(mv.size()) + " crc=" + crc_hex(mv),
            h.request("table commit " + crc_hex(mv)));
}

// A locked TABLE law with an all-`level` table outputs `level` whatever the angle.
void run_locked_table(Harness& h, meeso_test::DipoleSource* src) {
  h.due.sensor().set_field_source(src);
  h.step(50);
  ASSERT_EQ("ok table phase_deg=0", h.request("table"));
  h.step(2500);
}

TEST(TableProtocol, BootTableIsOneZeroPointReportedEverywhere) {
  Harness h;
  h.step(5);
  const std::string boot_crc = crc_hex({0});
  EXPECT_EQ("FBAC", boot_crc);
  EXPECT_NE(std::string::npos, h.request("id").find(" table_crc=" + boot_crc));
  EXPECT_NE(std::string::npos, h.request("status").find(" table_points=1 table_crc=" + boot_crc));
  EXPECT_EQ("ok table get points=1 crc=FBAC index=0 mv=0", h.request("table get"));
}

TEST(TableProtocol, UploadReadBackAndCrc) {
  Harness h;
  h.step(5);
  std::vector<int> mv;
  for (int i = 0; i < 64; ++i) mv.push_back((i * 131) % 6001 - 3000);
  upload(h, mv);
  const std::string crc = crc_hex(mv);
  std::vector<int> back;
  for (int idx = 0; idx < 64; idx += 16) {
    const std::string r = h.request("table get " + std::to_string(idx));
    const std::string head = "ok table get points=64 crc=" + crc + " index=" + std::to_string(idx) + " mv=";
    ASSERT_TRUE(starts(r, head.c_str())) << r;
    std::string rest = r.substr(head.size());
    size_t pos = 0;
    while (pos <= rest.size()) {
      size_t comma = rest.find(',', pos);
      if (comma == std::string::npos) comma = rest.size();
      back.push_back(atoi(rest.substr(pos, comma - pos).c_str()));
      pos = comma + 1;
    }
  }
  EXPECT_EQ(mv, back);
  EXPECT_NE(std::string::npos, h.request("status").find(" table_points=64 table_crc=" + crc));
  EXPECT_NE(std::string::npos, h.request("id").find(" table_crc=" + crc));
  EXPECT_TRUE(starts(h.request("table get 64"), "err 3 E_RANGE index=64 allowed [0,64)"));
}

TEST(TableProtocol, BadInputGetsCodedErrorsAndChangesNothing) {
  Harness h;
  meeso_test::DipoleSource src;
  const std::vector<int> a(8, 1000);
  h.step(5);
  upload(h, a);
  run_locked_table(h, &src);
  ASSERT_NEAR(1.0, h.due.fw().v_cmd_v(), kHalfCodeV);
  const std::string crc_a = crc_hex(a);
  // nothing open yet
  EXPECT_TRUE(starts(h.request("table put 0 5"), "err 9 E_TABLE no upload open"));
  EXPECT_TRUE(starts(h.request("table commit " + crc_a), "err 9 E_TABLE no upload open"));
  EXPECT_EQ("err 3 E_RANGE points=65 allowed [1,64]", h.request("table begin 65"));
  EXPECT_EQ("err 3 E_RANGE points=0 allowed [1,64]", h.request("table begin 0"));
  EXPECT_TRUE(starts(h.request("table begin"), "err 2 E_ARG usage: table begin"));
  EXPECT_TRUE(starts(h.request("table commit 12345"), "err 2 E_ARG"));
  // an upload of -2000 mV, with every kind of bad line on the way
  const std::vector<int> b(8, -2000);
  ASSERT_EQ("ok table begin points=8", h.request("table begin 8"));
  EXPECT_EQ("err 3 E_RANGE table[2]=3001 allowed [-3000,3000] mV; nothing written",
            h.request("table put 0 -2000 -2000 3001 -2000"));
  EXPECT_TRUE(starts(h.request("table put 0 -3500"), "err 3 E_RANGE table[0]=-3500"));
  EXPECT_TRUE(starts(h.request("table put 6 1 2 3"), "err 3 E_RANGE index=6 count=3 allowed points [0,8)"));
  EXPECT_TRUE(starts(h.request("table put 0 1.5"), "err 2 E_ARG 1.5 not an integer"));
  EXPECT_EQ("ok table put index=0 count=6 written=6/8", h.request(put_line(0, b, 6)));
  h.step(20);
  EXPECT_NEAR(1.0, h.due.fw().v_cmd_v(), kHalfCodeV) << "a half-written upload is never run";
  EXPECT_EQ("err 9 E_TABLE incomplete: written 6/8; table unchanged", h.request("table commit " + crc_hex(b)));
  EXPECT_EQ("ok table put index=6 count=2 written=8/8", h.request(put_line(6, b, 2)));
  EXPECT_EQ("err 9 E_TABLE crc=0000 expected " + crc_hex(b) + "; table unchanged", h.request("table commit 0000"));
  h.step(20);
  EXPECT_NEAR(1.0, h.due.fw().v_cmd_v(), kHalfCodeV) << "a refused commit changes nothing";
  EXPECT_NE(std::string::npos, h.request("status").find(" table_crc=" + crc_a));
  // the complete, matching upload runs from the next tick on
  ASSERT_EQ("ok table commit points=8 crc=" + crc_hex(b), h.request("table commit " + crc_hex(b)));
  h.step(2);
  EXPECT_NEAR(-2.0, h.due.fw().v_cmd_v(), kHalfCodeV);
  EXPECT_NE(std::string::npos, h.request("status").find(" table_crc=" + crc_hex(b)));
  // the mode keeps its phase parameter in range like any other
  EXPECT_TRUE(starts(h.request("table phase_deg=400"), "err 3 E_RANGE table.phase_deg=400 allowed [-360,360]"));
  EXPECT_TRUE(starts(h.request("table wobble"), "err 2 E_ARG"));
}

TEST(TableProtocol, TheTickNeverRunsAMixOfTwoTables) {
  // Alternate two constant tables as fast as the protocol allows: every tick's
  // output is one table's level or the other's, never anything between.
  Harness h;
  meeso_test::DipoleSource src;
  h.step(5);
  upload(h, std::vector<int>(64, 2500));
  run_locked_table(h, &src);
  for (int round = 0; round < 6; ++round) {
    const int level = round % 2 ? 2500 : -1500;
    const std::vector<int> t(64, level);
    std::vector<std::string> lines;
    lines.push_back("table begin 64");
    for (size_t i = 0; i < 64; i += 12) lines.push_back(put_line(i, t, 64 - i < 12 ? 64 - i : 12));
    lines.push_back("table commit " + crc_hex(t));
    lines.push_back("status");
    for (const std::string& line : lines) {
      const size_t before = h.replies.size();
      h.send(line);
      for (int k = 0; k < 40 && h.replies.size() == before; ++k) {
        h.step();
        const double v = h.due.fw().v_cmd_v();
        ASSERT_TRUE(fabs(v - 2.5) < kHalfCodeV || fabs(v + 1.5) < kHalfCodeV)
            << "round " << round << " v=" << v;
      }
      ASSERT_TRUE(starts(h.replies.back(), "ok ")) << h.replies.back();
    }
    h.step(2);
    EXPECT_NEAR(level / 1000.0, h.due.fw().v_cmd_v(), kHalfCodeV) << round;
  }
}

}  // namespace
