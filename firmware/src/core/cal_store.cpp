#include "cal_store.h"

#include <string.h>

#include "crc16.h"

namespace meeso {

// Out-of-class definitions: C++11 needs them when a constant is bound to a reference.
const uint32_t FlashPages::kPageBytes;
const uint8_t FlashPages::kSlots;
const uint32_t CalStore::kMagic;
const uint16_t CalStore::kVersion;
const uint16_t CalStore::kPayloadBytes;
const uint32_t CalStore::kRecordBytes;

namespace {

// Little-endian, field by field: the layout does not depend on the compiler's
// struct padding, and the native build reads what the Due wrote.
struct Writer {
  uint8_t* p;
  uint32_t at;
  void u16(uint16_t v) {
    p[at++] = static_cast<uint8_t>(v & 0xFF);
    p[at++] = static_cast<uint8_t>(v >> 8);
  }
  void u32(uint32_t v) {
    for (uint8_t i = 0; i < 4; ++i) p[at++] = static_cast<uint8_t>((v >> (8 * i)) & 0xFF);
  }
  void f32(float f) {
    uint32_t v;
    memcpy(&v, &f, sizeof v);
    u32(v);
  }
};

struct Reader {
  const uint8_t* p;
  uint32_t at;
  uint16_t u16() {
    const uint16_t v = static_cast<uint16_t>(p[at] | (p[at + 1] << 8));
    at += 2;
    return v;
  }
  uint32_t u32() {
    uint32_t v = 0;
    for (uint8_t i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[at + i]) << (8 * i);
    at += 4;
    return v;
  }
  float f32() {
    const uint32_t v = u32();
    float f;
    memcpy(&f, &v, sizeof f);
    return f;
  }
};

bool finite(float f) { return f == f && f < 3.0e38f && f > -3.0e38f; }

// a newer than b, with wrap-around.
bool newer(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b) > 0; }

}  // namespace

void CalStore::encode(const StoredCal& c, uint32_t seq, uint8_t* page) {
  memset(page, 0xFF, FlashPages::kPageBytes);
  Writer w = {page, 0};
  w.u32(kMagic);
  w.u16(kVersion);
  w.u16(kPayloadBytes);
  w.u32(seq);
  w.f32(c.cal.offset_x_ut);
  w.f32(c.cal.offset_y_ut);
  w.f32(c.cal.w_xx);
  w.f32(c.cal.w_xy);
  w.f32(c.cal.w_yx);
  w.f32(c.cal.w_yy);
  w.f32(c.cal.zero_rad);
  w.u16(c.cal_code_a);
  w.f32(c.cal_volts_a);
  w.u16(c.cal_code_b);
  w.f32(c.cal_volts_b);
  w.u16(crc16_ccitt(page, w.at));
}

bool CalStore::decode(const uint8_t* page, StoredCal* out, uint32_t* seq) {
  Reader r = {page, 0};
  if (r.u32() != kMagic || r.u16() != kVersion || r.u16() != kPayloadBytes) return false;
  const uint32_t body = kRecordBytes - 2;
  Reader crc = {page, body};
  if (crc.u16() != crc16_ccitt(page, body)) return false;
  StoredCal c;
  const uint32_t s = r.u32();
  c.cal.offset_x_ut = r.f32();
  c.cal.offset_y_ut = r.f32();
  c.cal.w_xx = r.f32();
  c.cal.w_xy = r.f32();
  c.cal.w_yx = r.f32();
  c.cal.w_yy = r.f32();
  c.cal.zero_rad = r.f32();
  c.cal_code_a = r.u16();
  c.cal_volts_a = r.f32();
  c.cal_code_b = r.u16();
  c.cal_volts_b = r.f32();
  const float all[] = {c.cal.offset_x_ut, c.cal.offset_y_ut, c.cal.w_xx, c.cal.w_xy,  c.cal.w_yx,
                       c.cal.w_yy,        c.cal.zero_rad,    c.cal_volts_a, c.cal_volts_b};
  for (uint8_t i = 0; i < sizeof all / sizeof all[0]; ++i) {
    if (!finite(all[i])) return false;
  }
  *out = c;
  *seq = s;
  return true;
}

CalStore::Load CalStore::load(FlashPages& flash, StoredCal* out, uint32_t* seq, int8_t* newest_slot) {
  uint8_t page[FlashPages::kPageBytes];
  bool found = false;
  *newest_slot = -1;
  for (uint8_t slot = 0; slot < FlashPages::kSlots; ++slot) {
    flash.read(slot, page);
    StoredCal c;
    uint32_t s = 0;
    if (!decode(page, &c, &s)) continue;
    if (!found || newer(s, *seq)) {
      found = true;
      *out = c;
      *seq = s;
      *newest_slot = static_cast<int8_t>(slot);
    }
  }
  return found ? Load::kLoaded : Load::kDefaults;
}

bool CalStore::save(FlashPages& flash, const StoredCal& c) {
  StoredCal old;
  uint32_t seq = 0;
  int8_t newest = -1;
  load(flash, &old, &seq, &newest);
  const uint8_t target = newest == 0 ? 1 : 0;
  uint8_t page[FlashPages::kPageBytes];
  encode(c, newest < 0 ? 1u : seq + 1u, page);
  return flash.erase_write(target, page);
}

}  // namespace meeso
