// Telemetry path: the tick leaves a TickSnapshot in a small single-producer /
// single-consumer ring (a copy, no formatting: the tick stays cheap); service()
// takes snapshots out and formats them only if the link has room for the whole
// line. A full ring or a full link drops the frame and counts it; `seq` is
// assigned when the frame is generated, so every drop shows as a gap.
#ifndef MEESO_CORE_TELEMETRY_H
#define MEESO_CORE_TELEMETRY_H

#include <stdint.h>

#include "firmware_types.h"
#include "text_format.h"

namespace meeso {

class TelemetryQueue {
 public:
  // Power of two; 8 frames = 8 ms of 1 kHz telemetry, more than one loop() pass.
  static const uint32_t kDepth = 8;

  TelemetryQueue() { reset(); }
  void reset();

  // Tick side. Sets s.seq; drops (and counts) when the ring is full.
  void push(const TickSnapshot& s);
  // Service side.
  bool pop(TickSnapshot* out);
  void count_link_drop() { ++link_drops_; }

  uint32_t drops() const { return queue_drops_ + link_drops_; }
  uint32_t generated() const { return seq_; }

 private:
  TickSnapshot ring_[kDepth];
  volatile uint32_t head_;  // written by the tick only
  volatile uint32_t tail_;  // written by service() only
  volatile uint32_t seq_;   // next frame number (tick)
  volatile uint32_t queue_drops_;
  volatile uint32_t link_drops_;
};

// "T <field> ...", the contract's telemetry fields in order (MEESO_TELEMETRY_FIELDS,
// docs/protocol.md), without the "*crc\r\n" (see finish_line in protocol.h).
void format_telemetry(const TickSnapshot& s, TextWriter& w);

}  // namespace meeso

#endif  // MEESO_CORE_TELEMETRY_H
