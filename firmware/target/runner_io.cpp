#include "runner_io.h"

#if defined(__arm__)
#include "semihost.h"
#else
#include <stdio.h>
#endif

namespace runner_io {

namespace {

uint8_t g_buf[4096];
uint32_t g_used = 0;
#if defined(__arm__)
int32_t g_file = -1;
#else
FILE* g_file = nullptr;
#endif

void flush() {
  if (g_used == 0) return;
#if defined(__arm__)
  if (g_file >= 0) semihost::write(g_file, g_buf, g_used);
#else
  if (g_file != nullptr) fwrite(g_buf, 1, g_used, g_file);
#endif
  g_used = 0;
}

}  // namespace

bool open(const char* path) {
  close();
#if defined(__arm__)
  g_file = semihost::open_write(path);
  return g_file >= 0;
#else
  g_file = fopen(path, "wb");
  return g_file != nullptr;
#endif
}

void write(const void* data, uint32_t len) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  while (len > 0) {
    if (g_used == sizeof(g_buf)) flush();
    uint32_t n = static_cast<uint32_t>(sizeof(g_buf)) - g_used;
    if (n > len) n = len;
    for (uint32_t i = 0; i < n; ++i) g_buf[g_used + i] = p[i];
    g_used += n;
    p += n;
    len -= n;
  }
}

void close() {
  flush();
#if defined(__arm__)
  if (g_file >= 0) semihost::close(g_file);
  g_file = -1;
#else
  if (g_file != nullptr) fclose(g_file);
  g_file = nullptr;
#endif
}

void print(const char* text) {
#if defined(__arm__)
  static int32_t out = -1;
  if (out < 0) out = semihost::open_write(":tt");
  uint32_t n = 0;
  while (text[n] != '\0') ++n;
  semihost::write(out, text, n);
  semihost::write(out, "\n", 1);
#else
  fputs(text, stdout);
  fputc('\n', stdout);
  fflush(stdout);
#endif
}

Line& Line::s(const char* text) {
  while (*text != '\0' && n_ + 1 < sizeof(buf_)) buf_[n_++] = *text++;
  buf_[n_] = '\0';
  return *this;
}

Line& Line::u(uint32_t v) {
  char t[12];
  int k = 0;
  do {
    t[k++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  while (k > 0 && n_ + 1 < sizeof(buf_)) buf_[n_++] = t[--k];
  buf_[n_] = '\0';
  return *this;
}

Line& Line::hex8(uint32_t v) {
  static const char kDigits[] = "0123456789abcdef";
  for (int shift = 28; shift >= 0 && n_ + 1 < sizeof(buf_); shift -= 4) {
    buf_[n_++] = kDigits[(v >> shift) & 0xFu];
  }
  buf_[n_] = '\0';
  return *this;
}

}  // namespace runner_io
