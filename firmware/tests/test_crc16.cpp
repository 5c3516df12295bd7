// CRC-16/CCITT-FALSE against values computed independently with Python's
// binascii.crc_hqx(data, 0xFFFF) (the host's implementation).
#include <gtest/gtest.h>

#include <string.h>

#include "crc16.h"

namespace {

uint16_t crc_of(const char* s) { return meeso::crc16_ccitt(s, strlen(s)); }

TEST(Crc16, CheckValueOf123456789) { EXPECT_EQ(0x29B1, crc_of("123456789")); }

TEST(Crc16, EmptyIsTheInitValue) { EXPECT_EQ(0xFFFF, meeso::crc16_ccitt("", 0)); }

TEST(Crc16, MatchesPythonCrcHqx) {
  EXPECT_EQ(0xB915, crc_of("A"));
  EXPECT_EQ(0xFA92, crc_of("@7 set sine.amplitude_v 2.5"));
  EXPECT_EQ(0x6D29, crc_of("ok ping tick=5"));
  uint8_t all[256];
  for (int i = 0; i < 256; ++i) all[i] = static_cast<uint8_t>(i);
  EXPECT_EQ(0x3FBD, meeso::crc16_ccitt(all, 256));  // crc_hqx(bytes(range(256)), 0xFFFF)
  EXPECT_EQ(0x3554, meeso::crc16_ccitt(all, 30));   // crc_hqx(bytes(range(30)), 0xFFFF)
}

TEST(Crc16, IncrementalEqualsOneShot) {
  const char* s = "@abc status";
  uint16_t crc = meeso::kCrc16Init;
  for (size_t i = 0; i < strlen(s); ++i) crc = meeso::crc16_update(crc, static_cast<uint8_t>(s[i]));
  EXPECT_EQ(crc_of(s), crc);
  // Chaining two halves through the init argument.
  EXPECT_EQ(crc_of(s), meeso::crc16_ccitt(s + 4, strlen(s) - 4, meeso::crc16_ccitt(s, 4)));
}

TEST(Crc16, DetectsEverySingleBitFlip) {
  char s[] = "set sine.amplitude_v 2.5";
  const uint16_t good = crc_of(s);
  for (size_t i = 0; i < strlen(s); ++i) {
    for (int b = 0; b < 8; ++b) {
      s[i] = static_cast<char>(s[i] ^ (1 << b));
      EXPECT_NE(good, crc_of(s)) << "byte " << i << " bit " << b;
      s[i] = static_cast<char>(s[i] ^ (1 << b));
    }
  }
}

}  // namespace
