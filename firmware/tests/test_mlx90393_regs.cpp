// Datasheet facts in mlx90393_regs.h against the worked numbers of
// docs/reference/mlx90393.md (a tag An is its §n). Expected values are the
// document's, not the code's.
#include <gtest/gtest.h>

#include "mlx90393_regs.h"

namespace meeso {
namespace {

using namespace mlx;

TEST(MlxRegs, ConversionTimePerAxisMatchesSheetA7) {
  // A7 "Fastest allowed TCONVM": OSR0/DF2 451 us, OSR1/DF1 579 us, OSR2/DF0 835 us.
  EXPECT_EQ(tconvm_us(0, 2), 451u);
  EXPECT_EQ(tconvm_us(1, 1), 579u);
  EXPECT_EQ(tconvm_us(2, 0), 835u);
  // The slowest corner by the same formula: 67 + 64*8*(2+128).
  EXPECT_EQ(tconvm_us(3, 7), 67u + 64u * 8u * 130u);
}

TEST(MlxRegs, SingleMeasurementFromIdleMatchesSheetA7) {
  // A7 rates: X+Y 1718 us, X+Y+Z 2169 us, XYZ+T 2428 us at OSR 0 / DF 2.
  EXPECT_EQ(sm_time_us(0, 2, 0, kAxisXY), 1718u);
  EXPECT_EQ(sm_time_us(0, 2, 0, kAxisX | kAxisY | kAxisZ), 2169u);
  EXPECT_EQ(sm_time_us(0, 2, 0, kAxisT | kAxisX | kAxisY | kAxisZ), 2428u);
  EXPECT_EQ(tconvt_us(0), 259u);  // 67 + 192
}

TEST(MlxRegs, ConversionOrderIsTXYZ) {
  // A2: T, X, Y, Z. After TSTBY 264 + TACTIVE 432 = 696 us the first one starts.
  EXPECT_EQ(conversion_start_us(0, 2, 0, kAxisXY, kAxisX), 696u);
  EXPECT_EQ(conversion_start_us(0, 2, 0, kAxisXY, kAxisY), 696u + 451u);
  EXPECT_EQ(conversion_start_us(0, 2, 0, kAxisT | kAxisXY, kAxisX), 696u + 259u);
  EXPECT_EQ(conversion_start_us(0, 2, 0, kAxisY, kAxisY), 696u);  // X not selected: Y goes first
}

TEST(MlxRegs, ExactlyThreeOsrDigFiltPairsAreIllegal) {
  int illegal = 0;
  for (uint8_t osr = 0; osr < 4; ++osr) {
    for (uint8_t df = 0; df < 8; ++df) {
      if (!osr_dig_filt_legal(osr, df)) ++illegal;
    }
  }
  EXPECT_EQ(illegal, 3);
  EXPECT_FALSE(osr_dig_filt_legal(0, 0));
  EXPECT_FALSE(osr_dig_filt_legal(0, 1));
  EXPECT_FALSE(osr_dig_filt_legal(1, 0));
  EXPECT_TRUE(osr_dig_filt_legal(0, 2));
  EXPECT_TRUE(osr_dig_filt_legal(2, 0));
  EXPECT_FALSE(osr_dig_filt_legal(4, 2));
  EXPECT_FALSE(osr_dig_filt_legal(0, 8));
}

TEST(MlxRegs, SensitivityTableA6) {
  EXPECT_FLOAT_EQ(lsb_xy_ut(7, 0), 0.150f);
  EXPECT_FLOAT_EQ(lsb_xy_ut(0, 0), 0.751f);
  EXPECT_FLOAT_EQ(lsb_z_ut(7, 0), 0.242f);
  EXPECT_FLOAT_EQ(lsb_z_ut(0, 0), 1.210f);
  // A6: AF's GAIN 7 XY rows are 0.150 / 0.300 / 0.601 / 1.202 for RES 0..3.
  EXPECT_NEAR(lsb_xy_ut(7, 1), 0.300f, 0.002f);
  EXPECT_NEAR(lsb_xy_ut(7, 2), 0.601f, 0.002f);
  EXPECT_NEAR(lsb_xy_ut(7, 3), 1.202f, 0.003f);
}

TEST(MlxRegs, RawDecodingByResA5) {
  EXPECT_EQ(decode_raw(0xFFFF, 0), -1);
  EXPECT_EQ(decode_raw(0x8000, 1), -32768);
  EXPECT_EQ(decode_raw(0x7FFF, 0), 32767);
  EXPECT_EQ(decode_raw(0x8000, 2), 0);
  EXPECT_EQ(decode_raw(0x7FFF, 2), -1);
  EXPECT_EQ(decode_raw(0xFFFF, 2), 32767);
  EXPECT_EQ(decode_raw(0x0000, 2), -32768);
  EXPECT_EQ(decode_raw(0x4000, 3), 0);
  EXPECT_EQ(decode_raw(0x3FFF, 3), -1);
  EXPECT_EQ(decode_raw(0x0000, 3), -16384);
}

TEST(MlxRegs, EncodeIsDecodeInverseAndClips) {
  for (uint8_t res = 0; res < 4; ++res) {
    for (int32_t c = -16000; c <= 16000; c += 997) {
      EXPECT_EQ(decode_raw(encode_raw(c, res), res), c) << "res " << int(res);
    }
  }
  EXPECT_EQ(encode_raw(100000, 0), 0x7FFF);
  EXPECT_EQ(encode_raw(-100000, 0), 0x8000);
  EXPECT_EQ(encode_raw(100000, 2), 0xFFFF);
  EXPECT_EQ(encode_raw(-100000, 2), 0x0000);
  EXPECT_EQ(encode_raw(100000, 3), 0x7FFF);
  EXPECT_EQ(encode_raw(-100000, 3), 0x0000);
}

TEST(MlxRegs, StatusDataCountA3) {
  // 2 * (D + 1) bytes follow.
  EXPECT_EQ(status_data_bytes(0x00), 2);
  EXPECT_EQ(status_data_bytes(0x01), 4);
  EXPECT_EQ(status_data_bytes(0x13), 8);
  EXPECT_EQ(status_d_for_bytes(4), 1);
  EXPECT_EQ(status_d_for_bytes(8), 3);
}

TEST(MlxRegs, RegisterFieldsA4) {
  // HALLCONF [3:0], GAIN_SEL [6:4]; OSR [1:0], DIG_FILT [4:2], RES_X [6:5], RES_Y [8:7], RES_Z [10:9].
  EXPECT_EQ(conf0_word(7), 0x007C);
  EXPECT_EQ(conf0_word(0), 0x000C);
  EXPECT_EQ(conf2_word(0, 2, 0, 0), 0x0008);
  EXPECT_EQ(conf2_word(3, 7, 3, 0), 0x0003 | 0x001C | 0x0060 | 0x0180 | 0x0600);
  EXPECT_EQ(reg_addr_byte(0x0A), 0x28);
}

TEST(MlxRegs, I2cTimingModelNearSheetEstimatesA7) {
  // A7: "RM of X+Y = 2 write + 6 read bytes ~ 180 us; SM + status ~ 90 us" at 400 kHz.
  const double rm_us = i2c_transfer_ns(1, 5) / 1000.0;
  const double sm_us = i2c_transfer_ns(1, 1) / 1000.0;
  EXPECT_NEAR(rm_us, 180.0, 15.0);
  EXPECT_NEAR(sm_us, 90.0, 15.0);
  EXPECT_EQ(kI2cByteNs, 22500u);  // 9 clocks at 400 kHz
}

}  // namespace
}  // namespace meeso
