#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "line_reader.h"

namespace {

using meeso::LineEvent;
using meeso::LineReader;

struct Out {
  std::vector<std::string> lines;
  int too_long = 0;
};

Out feed(LineReader& r, const std::string& bytes) {
  Out o;
  for (char c : bytes) {
    const LineEvent e = r.push(static_cast<uint8_t>(c));
    if (e == LineEvent::kLine) o.lines.push_back(std::string(r.data(), r.size()));
    if (e == LineEvent::kTooLong) ++o.too_long;
  }
  return o;
}

TEST(LineReader, AllThreeTerminators) {
  LineReader r;
  const Out o = feed(r, "a\nb\r\nc\rd\n");
  ASSERT_EQ(4u, o.lines.size());
  EXPECT_EQ("a", o.lines[0]);
  EXPECT_EQ("b", o.lines[1]);
  EXPECT_EQ("c", o.lines[2]);
  EXPECT_EQ("d", o.lines[3]);
}

TEST(LineReader, CrLfIsOneTerminatorButEmptyLinesAreIgnored) {
  LineReader r;
  const Out o = feed(r, "\r\n\n\r\rping\r\n\r\n");
  ASSERT_EQ(1u, o.lines.size());
  EXPECT_EQ("ping", o.lines[0]);
}

TEST(LineReader, NoTerminatorNoLine) {
  LineReader r;
  EXPECT_TRUE(feed(r, "status").lines.empty());
  EXPECT_EQ(1u, feed(r, "\n").lines.size());
}

TEST(LineReader, ExactlyMaxLengthIsAccepted) {
  LineReader r;
  const std::string s(meeso::kMaxLineLen, 'x');
  const Out o = feed(r, s + "\n");
  ASSERT_EQ(1u, o.lines.size());
  EXPECT_EQ(s, o.lines[0]);
  EXPECT_EQ(0, o.too_long);
}

TEST(LineReader, OneByteOverTheMaximumIsTooLong) {
  LineReader r;
  const std::string s(meeso::kMaxLineLen + 1, 'x');
  const Out o = feed(r, s + "\n");
  EXPECT_EQ(1, o.too_long);
  EXPECT_TRUE(o.lines.empty());
}

TEST(LineReader, OverlongLineIsReportedOnceAndDiscardedToItsEnd) {
  LineReader r;
  const std::string s(meeso::kMaxLineLen + 1, 'y');
  const Out o = feed(r, "@id7 " + s + s + s + "\nping\n");
  EXPECT_EQ(1, o.too_long);
  ASSERT_EQ(1u, o.lines.size());
  EXPECT_EQ("ping", o.lines[0]);  // the next line is intact: resync in one line
}

TEST(LineReader, OverlongKeepsItsHeadForTheIdEcho) {
  LineReader r;
  const std::string s = "@a1 " + std::string(200, 'z');
  LineEvent last = LineEvent::kNone;
  for (char c : s + "\n") last = r.push(static_cast<uint8_t>(c));
  ASSERT_EQ(LineEvent::kTooLong, last);
  EXPECT_EQ("@a1 ", std::string(r.data(), 4));
}

TEST(LineReader, BinaryGarbageThenResync) {
  LineReader r;
  std::string junk;
  for (int i = 0; i < 1000; ++i) junk.push_back(static_cast<char>((i * 37 + 11) & 0xFF));
  feed(r, junk);
  const Out o = feed(r, "\nid\n");
  ASSERT_FALSE(o.lines.empty());
  EXPECT_EQ("id", o.lines.back());
}

}  // namespace
