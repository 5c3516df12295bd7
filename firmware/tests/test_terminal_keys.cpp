// A person at a serial terminal (picocom, miniterm): the keys they press
// arrive as raw bytes. Line editing in the line reader, escaped echoes in the
// replies, end to end through one VirtualDue.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "line_reader.h"
#include "text_format.h"
#include "vdue_harness.h"
#include "virtual_due.h"

namespace {

using meeso::LineEvent;
using meeso::LineReader;
using meeso_test::Harness;

std::vector<std::string> lines_of(const std::string& bytes) {
  LineReader r;
  std::vector<std::string> out;
  for (char c : bytes) {
    if (r.push(static_cast<uint8_t>(c)) == LineEvent::kLine) out.push_back(std::string(r.data(), r.size()));
  }
  return out;
}

bool starts(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

TEST(TerminalKeys, BackspaceAndDeleteRemoveTheLastByte) {
  const std::vector<std::string> l = lines_of("pinh\bg\rstatux\x7fs\r");
  ASSERT_EQ(2u, l.size());
  EXPECT_EQ("ping", l[0]);
  EXPECT_EQ("status", l[1]);
}

TEST(TerminalKeys, BackspaceOnAnEmptyLineDoesNothing) {
  const std::vector<std::string> l = lines_of("\b\x7f\b\bid\r\x7f\r");
  ASSERT_EQ(1u, l.size());  // the second line was erased to nothing: no request
  EXPECT_EQ("id", l[0]);
}

TEST(TerminalKeys, CtrlCAndCtrlUDiscardTheLineWithoutSpoilingTheNext) {
  const std::vector<std::string> l = lines_of("dc 3\x03" "ping\rset x\x15id\r");
  ASSERT_EQ(2u, l.size());
  EXPECT_EQ("ping", l[0]);
  EXPECT_EQ("id", l[1]);
}

TEST(TerminalKeys, CtrlCEndsAnOverlongLineSoTheNextLineCounts) {
  LineReader r;
  int too_long = 0;
  std::vector<std::string> got;
  const std::string bytes = std::string(meeso::kMaxLineLen + 30, 'x') + "\x03" + "ping\n";
  for (char c : bytes) {
    const LineEvent e = r.push(static_cast<uint8_t>(c));
    if (e == LineEvent::kTooLong) ++too_long;
    if (e == LineEvent::kLine) got.push_back(std::string(r.data(), r.size()));
  }
  EXPECT_EQ(0, too_long);
  ASSERT_EQ(1u, got.size());
  EXPECT_EQ("ping", got[0]);
}

TEST(TerminalKeys, EchoedHostTextIsEscaped) {
  char buf[64];
  meeso::TextWriter w(buf, sizeof buf);
  const char raw[] = {'p', 'i', 'n', '\x01', 'g', '\\', '\x1b', '\xe9'};
  w.put(raw, sizeof raw);
  EXPECT_EQ("pin\\x01g\\\\\\x1B\\xE9", std::string(w.data(), w.size()));
}

TEST(TerminalKeys, ATypedSessionOnTheDevice) {
  Harness h;
  h.step(2);
  // Backspace (DEL, as picocom and miniterm send it) fixes a typo: the command runs.
  EXPECT_TRUE(starts(h.request("pinh\x7fg"), "ok ping tick=")) << h.replies.back();
  EXPECT_TRUE(starts(h.request("pinh\bg"), "ok ping tick=")) << h.replies.back();
  // Ctrl-C gives up on "dc 3": nothing runs, no reply, the next line is clean.
  const size_t before = h.replies.size();
  h.send_raw("dc 3\x03");
  h.step(5);
  EXPECT_EQ(before, h.replies.size());
  EXPECT_EQ("ok get mode=off", h.request("get mode"));
  // A control byte that is no editing key is shown escaped in the error.
  EXPECT_EQ("err 1 E_UNKNOWN pi\\x1Bng", h.request("pi\x1bng"));
  EXPECT_EQ("err 1 E_UNKNOWN frobnicate", h.request("frobnicate"));
  // Echo is for people only: a host's `set` cannot turn it on (its replies would be mangled).
  EXPECT_TRUE(starts(h.request("set term.echo 1"), "err 8 E_READONLY term.echo=1 is read-only; ")) << h.replies.back();
  EXPECT_EQ("ok get term.echo=0", h.request("get term.echo"));
}

// With `echo on` the device shows what a person types, as a terminal without local
// echo needs: Backspace erases on screen, Ctrl-C shows ^C; replies follow the echo.
TEST(TerminalKeys, EchoOnShowsTheTypedLine) {
  meeso::VirtualDue due(3);
  std::string out;
  auto type = [&](const std::string& bytes) {
    due.rx_write(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    for (int i = 0; i < 20; ++i) {
      due.step();
      uint8_t buf[512];
      size_t n;
      while ((n = due.tx_read(buf, sizeof buf)) > 0) out.append(reinterpret_cast<char*>(buf), n);
    }
  };
  type("id\r");
  EXPECT_EQ(std::string::npos, out.find("id\r\n")) << "no echo by default";
  type("echo on\r");
  EXPECT_NE(std::string::npos, out.find("ok echo on*")) << out;
  out.clear();
  type("pinh\x7fg\r");
  EXPECT_EQ(0u, out.find("pinh\b \bg\r\nok ping tick=")) << out;
  out.clear();
  type("\x7f\x7f");  // nothing to erase: nothing shown
  type("dc 3\x03");
  EXPECT_EQ("dc 3^C\r\n", out);
  out.clear();
  type("echo off\r");
  out.clear();
  type("ping\r");
  EXPECT_EQ(0u, out.find("ok ping tick=")) << out;
}

}  // namespace
