#include "line_reader.h"

namespace meeso {

void LineReader::reset() {
  len_ = 0;
  overflow_ = false;
  skip_lf_ = false;
  done_ = false;
  buf_[0] = '\0';
}

LineEvent LineReader::push(uint8_t byte) {
  if (done_) {
    len_ = 0;
    done_ = false;
  }
  if (byte == '\n' && skip_lf_) {
    skip_lf_ = false;
    return LineEvent::kNone;
  }
  skip_lf_ = (byte == '\r');
  if (byte == '\n' || byte == '\r') {
    buf_[len_] = '\0';
    const bool was_overflow = overflow_;
    overflow_ = false;
    done_ = true;
    if (was_overflow) return LineEvent::kTooLong;
    // An empty line is no request (a terminal's stray newline); nothing to answer.
    if (len_ == 0) return LineEvent::kNone;
    return LineEvent::kLine;
  }
  if (byte == kKeyInterrupt || byte == kKeyKillLine) {
    // Also ends an overlong line's swallowing: the person gave up on it.
    len_ = 0;
    overflow_ = false;
    buf_[0] = '\0';
    return LineEvent::kNone;
  }
  if (overflow_) return LineEvent::kNone;  // erasing cannot bring back what was cut
  if (byte == kKeyBackspace || byte == kKeyDelete) {
    if (len_ > 0) buf_[--len_] = '\0';
    return LineEvent::kNone;
  }
  if (len_ >= kMaxLineLen) {
    overflow_ = true;
    return LineEvent::kNone;
  }
  buf_[len_++] = static_cast<char>(byte);
  return LineEvent::kNone;
}

}  // namespace meeso
