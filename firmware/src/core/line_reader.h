// Byte -> line assembler for the host link. Accepts "\n", "\r\n" and "\r" as
// terminators (terminal programs send any of them). A line longer than
// kMaxLineLen is not truncated and executed: it is discarded up to its
// terminator and reported once, so a half-received command can never run.
//
// It is also the line editor of a person at a serial terminal (picocom,
// miniterm, the Arduino monitor send raw keys): Backspace (0x08) and DEL
// (0x7F, what most terminals send for the Backspace key) remove the last byte
// of the line, Ctrl-C (0x03) and Ctrl-U (0x15) discard the whole line
// unanswered. Without this, "pinh<BS>g" arrives as five bytes and a Ctrl-C
// pressed to give up on a line spoils the next one. No machine-written line
// contains these bytes (requests are printable ASCII), so the host is not
// affected.
#ifndef MEESO_CORE_LINE_READER_H
#define MEESO_CORE_LINE_READER_H

#include <stddef.h>
#include <stdint.h>

namespace meeso {

static const size_t kMaxLineLen = 120;  // bytes before the terminator (docs/protocol.md)

enum class LineEvent : uint8_t {
  kNone = 0,     // byte consumed, no complete line yet
  kLine = 1,     // a complete line is in data()/size() (terminator stripped)
  kTooLong = 2,  // an overlong line just ended; data() holds its first kMaxLineLen bytes
};

static const uint8_t kKeyBackspace = 0x08;  // ^H
static const uint8_t kKeyDelete = 0x7F;     // DEL: the Backspace key of most terminals
static const uint8_t kKeyInterrupt = 0x03;  // ^C: discard the line
static const uint8_t kKeyKillLine = 0x15;   // ^U: discard the line

class LineReader {
 public:
  LineReader() { reset(); }

  // Feed one byte. After kLine/kTooLong the line stays readable until the next push().
  // Editing keys return kNone: a discarded line gets no reply, like an empty one.
  LineEvent push(uint8_t byte);
  void reset();

  const char* data() const { return buf_; }
  size_t size() const { return len_; }
  // Bytes of the line being typed (0 right after a line ended): what Backspace can erase.
  size_t pending() const { return done_ ? 0 : len_; }

 private:
  char buf_[kMaxLineLen + 1];  // +1 keeps the line NUL-terminated for convenience
  size_t len_;
  bool overflow_;  // the current line exceeded kMaxLineLen; swallowing bytes until its end
  bool skip_lf_;   // the previous byte was '\r': a '\n' right after it ends nothing
  bool done_;      // the previous push() returned a line: start afresh
};

}  // namespace meeso

#endif  // MEESO_CORE_LINE_READER_H
