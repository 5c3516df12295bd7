// Output of the scenario runner: host files and stdout through semihosting on
// the Cortex-M3 image, through stdio natively. Both builds write the same
// bytes, so the files can be compared with cmp.
#ifndef MEESO_TARGET_RUNNER_IO_H
#define MEESO_TARGET_RUNNER_IO_H

#include <stdint.h>

namespace runner_io {

// One output file at a time, buffered (semihosting calls are slow traps).
bool open(const char* path);
void write(const void* data, uint32_t len);
void close();
// A line of text on stdout (no formatting: callers build it with Line).
void print(const char* text);

// A tiny fixed-buffer line builder: no printf in either build, so the output
// cannot depend on two different C libraries' number formatting.
class Line {
 public:
  Line() : n_(0) { buf_[0] = '\0'; }
  Line& s(const char* text);
  Line& u(uint32_t v);
  Line& hex8(uint32_t v);
  const char* c_str() const { return buf_; }
  uint32_t size() const { return n_; }

 private:
  char buf_[256];
  uint32_t n_;
};

}  // namespace runner_io

#endif  // MEESO_TARGET_RUNNER_IO_H
