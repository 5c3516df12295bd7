// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor),
// the checksum of every protocol line (docs/protocol.md). Bitwise rather than
// table-driven: a line is at most 120 bytes and the 512-byte table would cost
// more flash than the loop costs time in service().
#ifndef MEESO_CORE_CRC16_H
#define MEESO_CORE_CRC16_H

#include <stddef.h>
#include <stdint.h>

namespace meeso {

static const uint16_t kCrc16Init = 0xFFFFu;

inline uint16_t crc16_update(uint16_t crc, uint8_t byte) {
  crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(byte) << 8));
  for (int bit = 0; bit < 8; ++bit) {
    crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ 0x1021u) : static_cast<uint16_t>(crc << 1);
  }
  return crc;
}

inline uint16_t crc16_ccitt(const void* data, size_t len, uint16_t crc = kCrc16Init) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < len; ++i) crc = crc16_update(crc, p[i]);
  return crc;
}

}  // namespace meeso

#endif  // MEESO_CORE_CRC16_H
