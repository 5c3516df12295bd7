// Byte -> line assembler for the host link. Accepts "\n", "\r\n" and "\r" as
// terminators (terminal programs send any of them). A line longer than
// kMaxLineLen is not truncated and executed: it is discarded up to its
// terminator and reported once, so a half-received command can never run.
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

class LineReader {
 public:
  LineReader() { reset(); }

  // Feed one byte. After kLine/kTooLong the line stays readable until the next push().
  LineEvent push(uint8_t byte);
  void reset();

  const char* data() const { return buf_; }
  size_t size() const { return len_; }

 private:
  char buf_[kMaxLineLen + 1];  // +1 keeps the line NUL-terminated for convenience
  size_t len_;
  bool overflow_;  // the current line exceeded kMaxLineLen; swallowing bytes until its end
  bool skip_lf_;   // the previous byte was '\r': a '\n' right after it ends nothing
  bool done_;      // the previous push() returned a line: start afresh
};

}  // namespace meeso

#endif  // MEESO_CORE_LINE_READER_H
