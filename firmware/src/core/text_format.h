// The core's own number parsing and formatting. newlib's printf/strtof pull in
// ~20 KB of flash and double arithmetic, are slow without an FPU and differ
// between C libraries; these are small, use only integer and float operations
// in a fixed order, and so print and parse the same bits on x86-64 and on the
// Cortex-M3.
//
// Floats are printed exactly rounded (round half to even on the float's exact
// binary value, via 64-bit integer arithmetic), never through a lossy float
// scaling, so a printed value is the nearest decimal of the stored value.
#ifndef MEESO_CORE_TEXT_FORMAT_H
#define MEESO_CORE_TEXT_FORMAT_H

#include <stddef.h>
#include <stdint.h>

namespace meeso {

// Significant digits of format_float(): a float carries ~7.2 decimal digits,
// so 7 gives clean round values ("0.1", not "0.100000001").
static const unsigned kFloatSigDigits = 7;

// Parsers consume the whole token [s, s + len) or fail (return false, *out untouched).
// Decimal: [+-]digits[.digits][(e|E)[+-]digits], ".5" and "5." allowed; no nan/inf.
bool parse_float(const char* s, size_t len, float* out);
// Decimal [+-]digits, or 0x/0X hex; fails on int32 overflow.
bool parse_int(const char* s, size_t len, int32_t* out);
// Exactly four hex digits, either case (the protocol's "*XXXX").
bool parse_hex16(const char* s, size_t len, uint16_t* out);

// round(a * 10^k) for finite a >= 0, exactly, half to even. False if the
// result does not fit the exact 64-bit method.
bool scaled_round(float a, int k, uint64_t* out);

// Appends text to a fixed buffer; once something does not fit, nothing more is
// appended and overflow() stays true (the caller drops or truncates the line).
class TextWriter {
 public:
  TextWriter(char* buf, size_t cap) : buf_(buf), cap_(cap), len_(0), overflow_(cap == 0) {
    if (cap_ > 0) buf_[0] = '\0';
  }
  void put(char c);
  void put(const char* s);
  // Host text echoed in a reply (an unknown command, a bad value): bytes
  // outside printable ASCII are written as \xNN and a backslash as \\, so a
  // device line stays one printable line whatever the host sent and a person
  // sees which byte it was ("pin\x08g", not a terminal's rendering of it).
  void put(const char* s, size_t n);
  void put_u32(uint32_t v);
  void put_i32(int32_t v);
  void put_hex(uint32_t v, unsigned min_digits);  // upper case, no prefix
  void put_fixed(float v, unsigned places);       // "-12.3400"; "nan", "inf", "-inf"
  void put_float(float v);                        // kFloatSigDigits significant digits, trailing zeros cut

  const char* data() const { return buf_; }
  size_t size() const { return len_; }
  bool overflow() const { return overflow_; }
  void truncate(size_t n) {
    if (n < len_) {
      len_ = n;
      buf_[len_] = '\0';
      overflow_ = false;
    }
  }

 private:
  void put_u64(uint64_t v);
  bool put_special(float v);  // nan / inf; true if handled
  char* buf_;
  size_t cap_;  // including the terminating NUL
  size_t len_;
  bool overflow_;
};

}  // namespace meeso

#endif  // MEESO_CORE_TEXT_FORMAT_H
