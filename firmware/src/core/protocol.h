// Firmware side of the wire protocol (docs/protocol.md): framing of a received
// line ("[@id ]body[*crc]"), dispatch of the commands, coded errors, and the
// reply line with the id echoed and "*crc\r\n" appended. Pure text in, text
// out: everything the commands touch goes through CommandTarget, which the
// Firmware implements (and tests can fake).
#ifndef MEESO_CORE_PROTOCOL_H
#define MEESO_CORE_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#include "cal_persist.h"
#include "config.h"
#include "loopback.h"
#include "params.h"
#include "table_store.h"
#include "text_format.h"

namespace meeso {

static const size_t kMaxIdLen = 8;
// Device lines can be longer than the 120 bytes a request may have: `status`
// with an 8-character id, every counter at 10 digits and the calibration
// source is ~300 bytes.
static const size_t kMaxReplyLen = 320;

struct StatusView {
  uint8_t lock;  // LockState
  float theta_rad;
  float freq_hz;
  float v_cmd_v;
  uint16_t dac_code;
  uint32_t faults_active;
  uint32_t faults_latched;
  uint32_t overruns;
  uint32_t tele_drops;
  uint32_t rx_drops;
  uint32_t samples;
  uint32_t tick;
};

class CommandTarget {
 public:
  // The configuration commands see and edit: the latest accepted one (the
  // pending one if the tick has not adopted it yet).
  virtual const Config& accepted_config() const = 0;
  // A posted change has not reached the tick yet (-> E_BUSY for changes).
  virtual bool change_pending() const = 0;
  // Hand a validated config (and optionally a latched-fault clear) to the tick.
  virtual void post_change(const Config& cfg, bool clear_latched) = 0;
  virtual void status(StatusView* out) const = 0;
  virtual uint32_t boot_id() const = 0;
  virtual const char* port_name() const = 0;  // "usb", "uart", "pipe"
  virtual uint32_t link_bytes_per_s() const = 0;
  // Reset the MCU once this reply has left (protocol `reset`).
  virtual void reset_after_reply() = 0;
  // The TABLE law's tables (table begin/put/commit/get, and the CRC in status and id).
  virtual TableStore& tables() = 0;
  // The calibration in flash (`status`: cal=, cal_seq=) and `save`, which
  // writes the accepted calibration (the protocol has checked: mode OFF, no
  // change pending). Defaults for a target without flash pages.
  virtual CalState cal_state() const {
    CalState s = {CalSource::kDefaults, 0};
    return s;
  }
  virtual CalSaveResult save_cal() { return CalSaveResult::kNoFlash; }
  // The latest complete block of output read-back codes (protocol `loopback`);
  // false when there is none (no read-back on this board, or not yet).
  virtual bool loopback(LoopbackBlock* out) const {
    (void)out;
    return false;
  }

 protected:
  ~CommandTarget() {}
};

enum class FrameStatus : uint8_t {
  kOk = 0,
  kBadId = 1,   // "@" not followed by 1..8 letters/digits and a space
  kBadCrc = 2,  // "*" not followed by exactly four hex digits, or a mismatch
};

struct Frame {
  char id[kMaxIdLen + 1];  // NUL-terminated, empty if the line had no id
  const char* body;
  size_t body_len;
  bool had_crc;
};

// Splits a received line (terminator stripped). The id is extracted even when
// the CRC fails, so the error reply still carries it.
FrameStatus parse_frame(const char* line, size_t len, Frame* out);

// Executes one received line and writes exactly one reply line (with
// "*crc\r\n") into w.
void handle_line(CommandTarget& t, const char* line, size_t len, TextWriter& w);
// The reply to a line discarded for being too long; `head` is its first bytes
// (used only to echo an id).
void reply_too_long(const char* head, size_t len, TextWriter& w);

// Appends "*XXXX\r\n", the CRC over everything already in w. If the line did
// not fit, it is cut back to a short error so the host still gets one line.
void finish_line(TextWriter& w);

}  // namespace meeso

#endif  // MEESO_CORE_PROTOCOL_H
