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
static const uint8_t kRegCustomerCount = 0x20;  // 0x00..0x1F: the customer area (RAM, HS/HR with NV)
static const uint8_t kRegCount = 0x40;          // 0x20..0x3F: the Melexis area, readable, not writable
static const uint8_t kRegTref = 0x24;           // reference temperature word (RIOT's temperature formula)
inline uint8_t reg_addr_byte(uint8_t reg) { return static_cast<uint8_t>(reg << 2); }

// Register 0.
static const uint16_t kHallconfMask = 0x000F;
static const uint16_t kHallconfDefault = 0xC;  // power-up value, and the one the driver writes (A6)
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

// --- A6: sensitivity, uT per LSB, by [GAIN_SEL][RES] ------------------------
// The datasheet's sensitivity table, not RES0 x 2^RES: the two differ in
// places (GAIN 6 RES 1: 0.401, not 0.400; GAIN 1 RES 3: 4.840, not 4.808).
static const float kLsbXyUt[8][4] = {
    {0.751f, 1.502f, 3.004f, 6.009f}, {0.601f, 1.202f, 2.403f, 4.840f},
    {0.451f, 0.901f, 1.803f, 3.605f}, {0.376f, 0.751f, 1.502f, 3.004f},
    {0.300f, 0.601f, 1.202f, 2.403f}, {0.250f, 0.501f, 1.001f, 2.003f},
    {0.200f, 0.401f, 0.801f, 1.602f}, {0.150f, 0.300f, 0.601f, 1.202f},
};
static const float kLsbZUt[8][4] = {
    {1.210f, 2.420f, 4.840f, 9.680f}, {0.968f, 1.936f, 3.872f, 7.744f},
    {0.726f, 1.452f, 2.904f, 5.808f}, {0.605f, 1.210f, 2.420f, 4.840f},
    {0.484f, 0.968f, 1.936f, 3.872f}, {0.403f, 0.807f, 1.613f, 3.227f},
    {0.323f, 0.645f, 1.291f, 2.581f}, {0.242f, 0.484f, 0.968f, 1.936f},
};
// HALLCONF = 0x0 (the other documented Hall-plate setting). The reference
// drivers disagree on this table (A6); the emulator uses it, the driver never
// selects HALLCONF 0x0.
static const float kLsbXyHc0Ut[8][4] = {
    {0.787f, 1.573f, 3.146f, 6.292f}, {0.629f, 1.258f, 2.517f, 5.034f},
    {0.472f, 0.944f, 1.888f, 3.775f}, {0.393f, 0.787f, 1.573f, 3.146f},
    {0.315f, 0.629f, 1.258f, 2.517f}, {0.262f, 0.524f, 1.049f, 2.097f},
    {0.210f, 0.419f, 0.839f, 1.678f}, {0.157f, 0.315f, 0.629f, 1.258f},
};
static const float kLsbZHc0Ut[8][4] = {
    {1.267f, 2.534f, 5.068f, 10.137f}, {1.014f, 2.027f, 4.055f, 8.109f},
    {0.760f, 1.521f, 3.041f, 6.082f},  {0.634f, 1.267f, 2.534f, 5.068f},
    {0.507f, 1.014f, 2.027f, 4.055f},  {0.422f, 0.845f, 1.689f, 3.379f},
    {0.338f, 0.676f, 1.352f, 2.703f},  {0.253f, 0.507f, 1.014f, 2.027f},
};
static const uint8_t kHallconfAlt = 0x0;

// HALLCONF 0xC, the setting the driver writes.
inline float lsb_xy_ut(uint8_t gain_sel, uint8_t res) { return kLsbXyUt[gain_sel & 7u][res & 3u]; }
inline float lsb_z_ut(uint8_t gain_sel, uint8_t res) { return kLsbZUt[gain_sel & 7u][res & 3u]; }
// By HALLCONF: 0x0 has its own table; every other value is reported as
// unsupported by the emulator and read with the 0xC table.
inline bool hallconf_documented(uint8_t hallconf) {
  return hallconf == kHallconfDefault || hallconf == kHallconfAlt;
}
inline float lsb_ut(uint8_t hallconf, bool z_axis, uint8_t gain_sel, uint8_t res) {
  if (hallconf == kHallconfAlt) {
    return z_axis ? kLsbZHc0Ut[gain_sel & 7u][res & 3u] : kLsbXyHc0Ut[gain_sel & 7u][res & 3u];
  }
  return z_axis ? lsb_z_ut(gain_sel, res) : lsb_xy_ut(gain_sel, res);
}

// --- A5: raw word format ------------------------------------------------------
// TCMP_EN = 0: RES 0/1 two's complement; RES 2 unsigned with 0x8000 = zero
// field; RES 3 unsigned with 0x4000 = zero field. TCMP_EN = 1: unsigned with
// 0x8000 = zero field at every RES.
inline int32_t decode_raw(uint16_t word, uint8_t res, bool tcmp = false) {
  if (tcmp) return static_cast<int32_t>(word) - 0x8000;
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
// The output range (A5): +-22000 counts at RES 2 and +-11000 at RES 3 (the
// chip's ADC range seen through the RES divider); RES 0/1 are limited by the
// 16-bit word itself. A setting "fits" a field only inside this range.
inline int32_t full_scale_counts(uint8_t res) {
  switch (res & 3u) {
    case 2:
      return 22000;
    case 3:
      return 11000;
    default:
      return 32767;
  }
}
// Inverse of decode_raw, saturating at the output range (the emulator's encoder).
inline uint16_t encode_raw(int32_t counts, uint8_t res, bool tcmp = false) {
  const int32_t fs = full_scale_counts(res);
  const int32_t lo = ((res & 3u) <= 1u) ? -32768 : -fs;
  if (counts > fs) counts = fs;
  if (counts < lo) counts = lo;
  if (tcmp) return static_cast<uint16_t>(counts + 0x8000);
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

// --- A2: busy times ---------------------------------------------------------
// After RT the chip reloads its RAM from NV like a power-on reset (POR <= 1.6
// ms); the soft-reset time itself is not specified, so the emulator takes the
// POR bound [assumption]. HS programs the NV memory; no figure was found
// [assumption: 15 ms, longer than typical EEPROM programming]. A busy chip
// does not acknowledge new commands.
static const uint32_t kRtBusyUs = 1600;
static const uint32_t kHsBusyUs = 15000;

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
