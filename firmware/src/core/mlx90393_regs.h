// MLX90393 datasheet facts in one place, shared by the driver (core) and the
// register-level emulator (native), so the two cannot drift apart. Every
// number cites docs/reference/mlx90393.md (a tag An below is its §n), which
// restates the Melexis datasheet and, where it is silent, public drivers.
// Also holds the I2C transaction timing model both sides use to agree on when
// a command reaches the chip (the sample timestamps depend on it).
#ifndef MEESO_CORE_MLX90393_REGS_H
#define MEESO_CORE_MLX90393_REGS_H

#include <stdint.h>

namespace meeso {
namespace mlx {

// --- A2: command bytes (high nibble opcode, low nibble argument) ----------
static const uint8_t kCmdNop = 0x00;
static const uint8_t kCmdSb = 0x10;    // start burst | zyxt
static const uint8_t kCmdSwoc = 0x20;  // start wake-up-on-change | zyxt
static const uint8_t kCmdSm = 0x30;    // start single measurement | zyxt
static const uint8_t kCmdRm = 0x40;    // read measurement | zyxt
static const uint8_t kCmdRr = 0x50;    // read register: 0x50, reg << 2
static const uint8_t kCmdWr = 0x60;    // write register: 0x60, hi, lo, reg << 2
static const uint8_t kCmdEx = 0x80;    // exit burst/WOC to idle
static const uint8_t kCmdHr = 0xD0;    // NV -> RAM recall
static const uint8_t kCmdHs = 0xE0;    // RAM -> NV store (AF's 0x70 disagrees; A2 majority says 0xE0)
static const uint8_t kCmdRt = 0xF0;    // reset
static const uint8_t kOpcodeMask = 0xF0;

// zyxt argument bits (A2); the chip converts in the order T, X, Y, Z (A2, A5).
static const uint8_t kAxisT = 0x1;
static const uint8_t kAxisX = 0x2;
static const uint8_t kAxisY = 0x4;
static const uint8_t kAxisZ = 0x8;
static const uint8_t kAxisXY = kAxisX | kAxisY;

// --- A3: status byte -------------------------------------------------------
static const uint8_t kStatusBurst = 0x80;
static const uint8_t kStatusWoc = 0x40;
static const uint8_t kStatusSm = 0x20;
static const uint8_t kStatusError = 0x10;
static const uint8_t kStatusSed = 0x08;  // corrected NV bit error: informational only
static const uint8_t kStatusRs = 0x04;   // the chip reset since the last response
static const uint8_t kStatusDMask = 0x03;

// D1:D0 encode 2*(D+1) data bytes after the status (A3).
inline uint8_t status_data_bytes(uint8_t status) {
  return static_cast<uint8_t>(2u * ((status & kStatusDMask) + 1u));
}
// The D field for a response carrying n (2, 4, 6 or 8) data bytes.
inline uint8_t status_d_for_bytes(uint8_t n) {
  return static_cast<uint8_t>(((n / 2u) - 1u) & kStatusDMask);
}

// --- A4: register map (16-bit words; on the wire the address byte is reg << 2)
static const uint8_t kRegConf0 = 0x00;
static const uint8_t kRegConf1 = 0x01;
static const uint8_t kRegConf2 = 0x02;
static const uint8_t kRegUserFirst = 0x0A;  // 0x0A..0x1F free for user data (RIOT uses 0x0A as a probe)
static const uint8_t kRegCount = 0x20;      // RAM words the emulator models
inline uint8_t reg_addr_byte(uint8_t reg) { return static_cast<uint8_t>(reg << 2); }

// Register 0.
static const uint16_t kHallconfMask = 0x000F;
static const uint16_t kHallconfDefault = 0xC;  // the only HALLCONF the sensitivity table (A6) covers
static const uint8_t kGainShift = 4;
static const uint16_t kGainMask = 0x0070;
static const uint16_t kZSeriesBit = 0x0080;
static const uint16_t kBistBit = 0x0100;
// Register 1.
static const uint16_t kBurstRateMask = 0x003F;  // interval = value * 20 ms (A8)
static const uint8_t kBurstSelShift = 6;
static const uint16_t kBurstSelMask = 0x03C0;  // zyxt, T at bit 6 .. Z at bit 9
static const uint16_t kTcmpEnBit = 0x0400;
static const uint16_t kExtTrigBit = 0x0800;
static const uint16_t kWocDiffBit = 0x1000;
static const uint16_t kCommModeMask = 0x6000;
static const uint16_t kTrigIntSelBit = 0x8000;
// Register 2.
static const uint16_t kOsrMask = 0x0003;
static const uint8_t kDigFiltShift = 2;
static const uint16_t kDigFiltMask = 0x001C;
static const uint8_t kResXShift = 5;
static const uint8_t kResYShift = 7;
static const uint8_t kResZShift = 9;
static const uint16_t kResMask = 0x3;  // per axis, after shifting
static const uint8_t kOsr2Shift = 11;
static const uint16_t kOsr2Mask = 0x1800;

// Power-up / RT contents of registers 0..2. A4 only fixes HALLCONF = 0xC;
// GAIN_SEL 7 (the 1x gain the reference drivers treat as the base row) and
// zero elsewhere are this emulator's assumption. The driver writes all three
// registers and reads them back, so it never depends on these values.
static const uint16_t kConf0Default = static_cast<uint16_t>(kHallconfDefault | (7u << kGainShift));
static const uint16_t kConf1Default = 0x0000;
static const uint16_t kConf2Default = 0x0000;

inline uint16_t conf0_word(uint8_t gain_sel) {
  return static_cast<uint16_t>(kHallconfDefault | ((gain_sel & 0x7u) << kGainShift));
}
inline uint16_t conf2_word(uint8_t osr, uint8_t dig_filt, uint8_t res_xyz, uint8_t osr2) {
  return static_cast<uint16_t>((osr & 0x3u) | ((dig_filt & 0x7u) << kDigFiltShift) |
                               ((res_xyz & 0x3u) << kResXShift) | ((res_xyz & 0x3u) << kResYShift) |
                               ((res_xyz & 0x3u) << kResZShift) | ((osr2 & 0x3u) << kOsr2Shift));
}

// --- A6: sensitivity at HALLCONF 0xC, uT per LSB at RES 0, by GAIN_SEL -----
// RES = n multiplies the LSB by 2^n (A6).
static const float kLsbXyRes0Ut[8] = {0.751f, 0.601f, 0.451f, 0.376f, 0.300f, 0.250f, 0.200f, 0.150f};
static const float kLsbZRes0Ut[8] = {1.210f, 0.968f, 0.726f, 0.605f, 0.484f, 0.403f, 0.323f, 0.242f};

inline float lsb_xy_ut(uint8_t gain_sel, uint8_t res) {
  return kLsbXyRes0Ut[gain_sel & 7u] * static_cast<float>(1u << (res & 3u));
}
inline float lsb_z_ut(uint8_t gain_sel, uint8_t res) {
  return kLsbZRes0Ut[gain_sel & 7u] * static_cast<float>(1u << (res & 3u));
}

// --- A5: raw word decoding by RES (TCMP_EN = 0) -----------------------------
// RES 0/1: two's complement. RES 2: unsigned, 0x8000 = zero field. RES 3:
// unsigned, 0x4000 = zero field. The RES 3 centre implies a 15-bit span
// (0..0x7FFF), so its usable magnitude is 16383 counts (derived).
inline int32_t decode_raw(uint16_t word, uint8_t res) {
  switch (res & 3u) {
    case 0:
    case 1:
      return static_cast<int32_t>(static_cast<int16_t>(word));
    case 2:
      return static_cast<int32_t>(word) - 0x8000;
    default:
      return static_cast<int32_t>(word) - 0x4000;
  }
}
// Largest |counts| a RES setting can represent without clipping.
inline int32_t full_scale_counts(uint8_t res) { return (res & 3u) == 3u ? 16383 : 32767; }
// Inverse of decode_raw for in-range counts (the emulator's encoder).
inline uint16_t encode_raw(int32_t counts, uint8_t res) {
  const int32_t fs = full_scale_counts(res);
  const int32_t lo = ((res & 3u) <= 1u) ? -32768 : -fs - 1;
  if (counts > fs) counts = fs;
  if (counts < lo) counts = lo;
  switch (res & 3u) {
    case 0:
    case 1:
      return static_cast<uint16_t>(static_cast<int16_t>(counts));
    case 2:
      return static_cast<uint16_t>(counts + 0x8000);
    default:
      return static_cast<uint16_t>(counts + 0x4000);
  }
}

// --- A7: conversion timing, microseconds ------------------------------------
static const uint32_t kTstbyUs = 264;     // standby -> active
static const uint32_t kTactiveUs = 432;   // active setup before the first conversion
static const uint32_t kTconvEndUs = 120;  // wrap-up after the last conversion

// Per magnetic axis: TCONVM = 67 + 64 * 2^OSR * (2 + 2^DIG_FILT).
inline uint32_t tconvm_us(uint8_t osr, uint8_t dig_filt) {
  return 67u + 64u * (1u << (osr & 3u)) * (2u + (1u << (dig_filt & 7u)));
}
// Temperature: TCONVT = 67 + 192 * 2^OSR2.
inline uint32_t tconvt_us(uint8_t osr2) { return 67u + 192u * (1u << (osr2 & 3u)); }

inline uint8_t magnetic_axes(uint8_t zyxt) {
  return static_cast<uint8_t>(((zyxt >> 1) & 1u) + ((zyxt >> 2) & 1u) + ((zyxt >> 3) & 1u));
}
// Offset, from the moment the SM command is received, at which the
// conversion of the quantity `axis_bit` starts (T, X, Y, Z order, A2).
inline uint32_t conversion_start_us(uint8_t osr, uint8_t dig_filt, uint8_t osr2, uint8_t zyxt,
                                    uint8_t axis_bit) {
  uint32_t t = kTstbyUs + kTactiveUs;
  if (axis_bit == kAxisT) return t;
  if (zyxt & kAxisT) t += tconvt_us(osr2);
  const uint32_t m = tconvm_us(osr, dig_filt);
  if (axis_bit == kAxisX) return t;
  if (zyxt & kAxisX) t += m;
  if (axis_bit == kAxisY) return t;
  if (zyxt & kAxisY) t += m;
  return t;  // Z
}
// One single measurement started from idle, command to data ready:
// TSTBY + TACTIVE + m * TCONVM (+ TCONVT) + TCONV_END.
inline uint32_t sm_time_us(uint8_t osr, uint8_t dig_filt, uint8_t osr2, uint8_t zyxt) {
  uint32_t t = kTstbyUs + kTactiveUs + magnetic_axes(zyxt) * tconvm_us(osr, dig_filt) + kTconvEndUs;
  if (zyxt & kAxisT) t += tconvt_us(osr2);
  return t;
}

// A7: (OSR, DIG_FILT) in {(0,0), (0,1), (1,0)} is not permitted.
inline bool osr_dig_filt_legal(uint8_t osr, uint8_t dig_filt) {
  if (osr > 3u || dig_filt > 7u) return false;
  if (osr == 0u && dig_filt <= 1u) return false;
  if (osr == 1u && dig_filt == 0u) return false;
  return true;
}

// --- A5: temperature --------------------------------------------------------
// 46244 LSB at 25 degC, 45.2 LSB/degC (the TY/AVSA formula; RIOT differs).
static const uint16_t kTempRaw25C = 46244;
static const float kTempLsbPerDegC = 45.2f;

// --- I2C transaction timing model at 400 kHz (A7, derived) ------------------
// 9 clocks per byte = 22.5 us; START and STOP each modelled as one bit time.
// A phase is START + address byte + n data bytes + STOP. Both the emulated
// bus and the driver's timestamp use these, so natively they agree exactly;
// on the Due the real TWI adds a few us of software latency (not modelled).
static const uint32_t kI2cBitNs = 2500;
static const uint32_t kI2cByteNs = 9u * kI2cBitNs;
static const uint32_t kI2cStartNs = kI2cBitNs;
static const uint32_t kI2cStopNs = kI2cBitNs;

inline uint32_t i2c_phase_ns(uint8_t data_bytes) {
  return kI2cStartNs + (1u + data_bytes) * kI2cByteNs + kI2cStopNs;
}
// Whole transaction: a write phase (always, even with tx_len 0: address probe)
// and, if rx_len > 0, a read phase.
inline uint32_t i2c_transfer_ns(uint8_t tx_len, uint8_t rx_len) {
  uint32_t t = 0;
  if (tx_len > 0 || rx_len == 0) t += i2c_phase_ns(tx_len);
  if (rx_len > 0) t += i2c_phase_ns(rx_len);
  return t;
}
// The instant, after the transaction starts, at which the chip has the whole
// command (end of the last written byte): the reference for an SM's timing.
inline uint32_t i2c_command_received_ns(uint8_t tx_len) {
  return kI2cStartNs + (1u + tx_len) * kI2cByteNs;
}

}  // namespace mlx
}  // namespace meeso

#endif  // MEESO_CORE_MLX90393_REGS_H
