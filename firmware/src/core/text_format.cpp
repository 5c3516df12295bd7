#include "text_format.h"

#include <string.h>

namespace meeso {
namespace {

// Powers of ten that are exact in a float (10^10 = 2^10 * 5^10, 5^10 < 2^24).
const float kPow10f[11] = {1.0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f};

uint64_t pow10_u64(int k) {  // k in [0, 19]
  uint64_t p = 1;
  for (int i = 0; i < k; ++i) p *= 10u;
  return p;
}

uint64_t pow5_u64(int k) {  // k in [0, 27]
  uint64_t p = 1;
  for (int i = 0; i < k; ++i) p *= 5u;
  return p;
}

int digit_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Shift right by r with round half to even.
uint64_t shift_round(uint64_t p, int r) {
  if (r <= 0) return p;
  if (r >= 64) return 0;  // p < 2^63 here, so the value is below one half
  const uint64_t q = p >> r;
  const uint64_t rem = p & ((static_cast<uint64_t>(1) << r) - 1u);
  const uint64_t half = static_cast<uint64_t>(1) << (r - 1);
  if (rem > half || (rem == half && (q & 1u))) return q + 1u;
  return q;
}

}  // namespace

bool scaled_round(float a, int k, uint64_t* out) {
  uint32_t bits;
  memcpy(&bits, &a, sizeof bits);
  if (bits & 0x80000000u) return false;
  const uint32_t exp_field = (bits >> 23) & 0xFFu;
  if (exp_field == 0xFFu) return false;
  uint64_t m = bits & 0x7FFFFFu;
  int e;
  if (exp_field == 0) {
    e = -149;
  } else {
    m |= 0x800000u;
    e = static_cast<int>(exp_field) - 150;
  }
  if (m == 0) {
    *out = 0;
    return true;
  }
  if (k >= 0) {
    if (k > 17) return false;  // m * 5^k must stay below 2^63
    const uint64_t p = m * pow5_u64(k);
    const int s = e + k;  // a * 10^k = m * 5^k * 2^(e + k)
    if (s >= 0) {
      if (s >= 63 || (p >> (63 - s)) != 0) return false;
      *out = p << s;
    } else {
      *out = shift_round(p, -s);
    }
    return true;
  }
  // k < 0: only used for large values, where the float is an integer (e >= 0).
  if (k < -19) return false;
  if (e < 0 || e > 39) return false;  // a non-integer float needs no scaling down here
  const uint64_t x = m << e;
  const uint64_t d = pow10_u64(-k);
  uint64_t q = x / d;
  const uint64_t r = x % d;
  if (2u * r > d || (2u * r == d && (q & 1u))) ++q;
  *out = q;
  return true;
}

bool parse_float(const char* s, size_t len, float* out) {
  size_t i = 0;
  bool neg = false;
  if (i < len && (s[i] == '+' || s[i] == '-')) {
    neg = (s[i] == '-');
    ++i;
  }
  uint64_t mant = 0;
  int sig = 0;   // significant digits kept in mant
  int dexp = 0;  // decimal exponent of mant
  int ndigits = 0;
  bool dot = false;
  for (; i < len; ++i) {
    const char c = s[i];
    if (c == '.') {
      if (dot) return false;
      dot = true;
      continue;
    }
    if (c < '0' || c > '9') break;
    ++ndigits;
    const int d = c - '0';
    if (sig < 18) {
      mant = mant * 10u + static_cast<uint64_t>(d);
      if (mant != 0) ++sig;
      if (dot) --dexp;
    } else if (!dot) {
      ++dexp;  // digits beyond 18 significant ones only scale the value
    }
  }
  if (ndigits == 0) return false;
  if (i < len) {
    if (s[i] != 'e' && s[i] != 'E') return false;
    ++i;
    bool eneg = false;
    if (i < len && (s[i] == '+' || s[i] == '-')) {
      eneg = (s[i] == '-');
      ++i;
    }
    if (i >= len) return false;
    int ev = 0;
    for (; i < len; ++i) {
      if (s[i] < '0' || s[i] > '9') return false;
      if (ev < 1000) ev = ev * 10 + (s[i] - '0');
    }
    dexp += eneg ? -ev : ev;
  }
  float f = static_cast<float>(mant);
  if (mant != 0) {
    int q = dexp;
    while (q >= 10 && f < 3.0e38f) {
      f *= kPow10f[10];
      q -= 10;
    }
    if (q > 10) q = 10;  // already infinite or about to be: rejected below
    while (q <= -10 && f > 0.0f) {
      f /= kPow10f[10];
      q += 10;
    }
    if (q > 0) f *= kPow10f[q];
    if (q < 0 && q > -10) f /= kPow10f[-q];
  }
  // Reject what overflowed to infinity (f - f is NaN only for infinities).
  if (!(f - f == 0.0f)) return false;
  *out = neg ? -f : f;
  return true;
}

bool parse_int(const char* s, size_t len, int32_t* out) {
  size_t i = 0;
  bool neg = false;
  if (i < len && (s[i] == '+' || s[i] == '-')) {
    neg = (s[i] == '-');
    ++i;
  }
  uint32_t base = 10;
  if (i + 1 < len && s[i] == '0' && (s[i + 1] == 'x' || s[i + 1] == 'X')) {
    base = 16;
    i += 2;
  }
  if (i >= len) return false;
  uint64_t v = 0;
  for (; i < len; ++i) {
    const int d = digit_value(s[i]);
    if (d < 0 || static_cast<uint32_t>(d) >= base) return false;
    v = v * base + static_cast<uint64_t>(d);
    if (v > 0x80000000u) return false;
  }
  if (!neg && v > 0x7FFFFFFFu) return false;
  *out = neg ? static_cast<int32_t>(-static_cast<int64_t>(v)) : static_cast<int32_t>(v);
  return true;
}

bool parse_hex16(const char* s, size_t len, uint16_t* out) {
  if (len != 4) return false;
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) {
    const int d = digit_value(s[i]);
    if (d < 0) return false;
    v = (v << 4) | static_cast<uint32_t>(d);
  }
  *out = static_cast<uint16_t>(v);
  return true;
}

void TextWriter::put(char c) {
  if (overflow_) return;
  if (len_ + 1 >= cap_) {
    overflow_ = true;
    return;
  }
  buf_[len_++] = c;
  buf_[len_] = '\0';
}

void TextWriter::put(const char* s) {
  while (*s) put(*s++);
}

void TextWriter::put(const char* s, size_t n) {
  static const char kHex[] = "0123456789ABCDEF";
  for (size_t i = 0; i < n; ++i) {
    const uint8_t b = static_cast<uint8_t>(s[i]);
    if (b == '\\') {
      put('\\');
      put('\\');
    } else if (b < 0x20 || b >= 0x7F) {
      put('\\');
      put('x');
      put(kHex[b >> 4]);
      put(kHex[b & 0x0F]);
    } else {
      put(static_cast<char>(b));
    }
  }
}

void TextWriter::put_u64(uint64_t v) {
  char tmp[21];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + static_cast<int>(v % 10u));
    v /= 10u;
  } while (v != 0);
  while (n > 0) put(tmp[--n]);
}

void TextWriter::put_u32(uint32_t v) {
  // 32-bit division keeps the Cortex-M3 off the 64-bit division helper.
  char tmp[11];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + static_cast<int>(v % 10u));
    v /= 10u;
  } while (v != 0);
  while (n > 0) put(tmp[--n]);
}

void TextWriter::put_i32(int32_t v) {
  if (v < 0) {
    put('-');
    put_u32(static_cast<uint32_t>(-(static_cast<int64_t>(v))));
  } else {
    put_u32(static_cast<uint32_t>(v));
  }
}

void TextWriter::put_hex(uint32_t v, unsigned min_digits) {
  static const char kHex[] = "0123456789ABCDEF";
  char tmp[8];
  unsigned n = 0;
  do {
    tmp[n++] = kHex[v & 0xFu];
    v >>= 4;
  } while (v != 0 && n < 8);
  while (n < min_digits && n < 8) tmp[n++] = '0';
  while (n > 0) put(tmp[--n]);
}

bool TextWriter::put_special(float v) {
  if (v != v) {
    put("nan");
    return true;
  }
  if (v - v != 0.0f) {
    put(v < 0.0f ? "-inf" : "inf");
    return true;
  }
  return false;
}

void TextWriter::put_fixed(float v, unsigned places) {
  if (put_special(v)) return;
  if (places > 9) places = 9;
  float a = v < 0.0f ? -v : v;
  if (a == 0.0f) a = 0.0f;  // -0 -> +0: the exact method wants a clear sign bit
  uint64_t n;
  if (!scaled_round(a, static_cast<int>(places), &n)) {
    put_float(v);  // beyond 2^63 / 10^places: no fixed form fits a line anyway
    return;
  }
  if (v < 0.0f && n != 0) put('-');
  const uint64_t scale = pow10_u64(static_cast<int>(places));
  put_u64(n / scale);
  if (places == 0) return;
  put('.');
  uint64_t frac = n % scale;
  char tmp[10];
  for (unsigned i = 0; i < places; ++i) {
    tmp[places - 1 - i] = static_cast<char>('0' + static_cast<int>(frac % 10u));
    frac /= 10u;
  }
  put(tmp, places);
}

void TextWriter::put_float(float v) {
  if (put_special(v)) return;
  if (v == 0.0f) {
    put('0');
    return;
  }
  float a = v < 0.0f ? -v : v;
  // Bring a into the range the exact method covers; the few values outside it
  // (|v| < 1e-9 or > 1e18) lose a little precision, which no parameter needs.
  int shift = 0;
  while (a < 1e-9f) {
    a *= kPow10f[10];
    shift -= 10;
  }
  while (a > 1e18f) {
    a /= kPow10f[10];
    shift += 10;
  }
  // Estimate the decimal exponent, then fix it from the exact rounding.
  int e10 = 0;
  float p = 1.0f;
  while (a >= p * 10.0f && e10 < 19) {
    p *= 10.0f;
    ++e10;
  }
  while (a < p && e10 > -10) {
    p /= 10.0f;
    --e10;
  }
  const uint64_t lo = pow10_u64(kFloatSigDigits - 1);
  const uint64_t hi = pow10_u64(kFloatSigDigits);
  uint64_t n = 0;
  for (int attempt = 0; attempt < 4; ++attempt) {
    if (!scaled_round(a, static_cast<int>(kFloatSigDigits) - 1 - e10, &n)) {
      put("nan");  // unreachable for the ranges above; never print a wrong number
      return;
    }
    if (n >= hi) {
      ++e10;
    } else if (n < lo) {
      --e10;
    } else {
      break;
    }
  }
  e10 += shift;
  char digits[kFloatSigDigits];
  for (int i = static_cast<int>(kFloatSigDigits) - 1; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + static_cast<int>(n % 10u));
    n /= 10u;
  }
  int nd = static_cast<int>(kFloatSigDigits);
  while (nd > 1 && digits[nd - 1] == '0') --nd;
  if (v < 0.0f) put('-');
  if (e10 >= -5 && e10 < 10) {
    if (e10 < 0) {
      put("0.");
      for (int i = -1; i > e10; --i) put('0');
      put(digits, static_cast<size_t>(nd));
    } else {
      for (int i = 0; i <= e10; ++i) put(i < nd ? digits[i] : '0');
      if (nd > e10 + 1) {
        put('.');
        put(digits + e10 + 1, static_cast<size_t>(nd - e10 - 1));
      }
    }
  } else {
    put(digits[0]);
    if (nd > 1) {
      put('.');
      put(digits + 1, static_cast<size_t>(nd - 1));
    }
    put('e');
    put_i32(e10);
  }
}

}  // namespace meeso
