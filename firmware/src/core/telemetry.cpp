#include "telemetry.h"

namespace meeso {

namespace {
// Orders the ring slot's data before the index that publishes it: the tick is
// an ISR on the Due and may interrupt service() at any instruction.
inline void compiler_fence() { __atomic_signal_fence(__ATOMIC_SEQ_CST); }
}  // namespace

void TelemetryQueue::reset() {
  head_ = 0;
  tail_ = 0;
  seq_ = 0;
  queue_drops_ = 0;
  link_drops_ = 0;
}

void TelemetryQueue::push(const TickSnapshot& s) {
  const uint32_t seq = seq_;
  seq_ = seq + 1u;
  const uint32_t head = head_;
  if (head - tail_ >= kDepth) {
    queue_drops_ = queue_drops_ + 1u;
    return;
  }
  TickSnapshot& slot = ring_[head & (kDepth - 1u)];
  slot = s;
  slot.seq = seq;
  compiler_fence();
  head_ = head + 1u;
}

bool TelemetryQueue::pop(TickSnapshot* out) {
  const uint32_t tail = tail_;
  if (tail == head_) return false;
  compiler_fence();
  *out = ring_[tail & (kDepth - 1u)];
  compiler_fence();
  tail_ = tail + 1u;
  return true;
}

namespace {
// One field of a frame per contract kind (MEESO_TELEMETRY_FIELDS).
inline void put_field_u32(TextWriter& w, uint32_t v, unsigned) { w.put_u32(v); }
inline void put_field_fixed(TextWriter& w, float v, unsigned digits) { w.put_fixed(v, digits); }
inline void put_field_hex(TextWriter& w, uint32_t v, unsigned) { w.put_hex(v, 1); }
}  // namespace

void format_telemetry(const TickSnapshot& s, TextWriter& w) {
  w.put('T');
#define MEESO_X(member, kind, digits) \
  w.put(' ');                         \
  put_field_##kind(w, s.member, digits);
  MEESO_TELEMETRY_FIELDS(MEESO_X)
#undef MEESO_X
}

}  // namespace meeso
