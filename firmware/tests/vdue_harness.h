// Test helpers around one VirtualDue: send request lines, collect reply /
// telemetry / event lines (CRC-checked), dump the whole configuration through
// the parameter table, and a rotating-dipole field source.
#ifndef MEESO_TESTS_VDUE_HARNESS_H
#define MEESO_TESTS_VDUE_HARNESS_H

#include <gtest/gtest.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <string>
#include <vector>

#include "crc16.h"
#include "params.h"
#include "text_format.h"
#include "virtual_due.h"

namespace meeso_test {

inline std::string with_crc(const std::string& s) {
  char hex[5];
  meeso::TextWriter w(hex, sizeof hex);
  w.put_hex(meeso::crc16_ccitt(s.data(), s.size()), 4);
  return s + "*" + hex;
}

struct Frame {
  uint32_t seq, tick;
  double bx, by, theta, freq;
  int lock;
  double v;
  int code;
  uint32_t faults;
  uint32_t tick_us;
};

class Harness {
 public:
  explicit Harness(uint64_t seed = 1) : due(seed), bad_crc_lines(0) {}

  void send_raw(const std::string& bytes) {
    due.rx_write(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  void send(const std::string& line) { send_raw(line + "\n"); }

  // Moves device output into the line lists.
  void drain() {
    uint8_t buf[4096];
    size_t n;
    while ((n = due.tx_read(buf, sizeof buf)) > 0) partial_.append(reinterpret_cast<char*>(buf), n);
    size_t pos;
    while ((pos = partial_.find("\r\n")) != std::string::npos) {
      std::string line = partial_.substr(0, pos);
      partial_.erase(0, pos + 2);
      classify_(line);
    }
  }

  void step(uint32_t n = 1) {
    for (uint32_t i = 0; i < n; ++i) {
      due.step();
      drain();
    }
  }

  // Sends one request and runs ticks until its reply arrives (at most max_ticks).
  std::string request(const std::string& line, uint32_t max_ticks = 20) {
    const size_t before = replies.size();
    send(line);
    for (uint32_t i = 0; i < max_ticks && replies.size() == before; ++i) step();
    if (replies.size() == before) return "<no reply>";
    return replies.back();
  }

  std::string config_dump() const { return dump(due.fw().config()); }

  static std::string dump(const meeso::Config& c) {
    std::string s;
    for (size_t i = 0; i < meeso::param_count(); ++i) {
      const meeso::ParamDesc& d = *meeso::param_at(i);
      char buf[64];
      meeso::TextWriter w(buf, sizeof buf);
      meeso::param_format_value(c, d, w);
      // Exact bits too: the formatted value could hide a last-digit change.
      char bits[16];
      meeso::TextWriter wb(bits, sizeof bits);
      const float f = meeso::param_get_float(c, d);
      uint32_t u;
      memcpy(&u, &f, sizeof u);
      wb.put_hex(u, 8);
      s += std::string(d.name) + "=" + w.data() + "/" + bits + " ";
    }
    return s;
  }

  meeso::VirtualDue due;
  std::vector<std::string> replies;  // without *crc
  std::vector<std::string> events;
  std::vector<Frame> frames;
  int bad_crc_lines;

 private:
  void classify_(const std::string& line) {
    const size_t star = line.rfind('*');
    if (star == std::string::npos || star + 5 != line.size()) {
      ++bad_crc_lines;
      ADD_FAILURE() << "device line without *crc: " << line;
      return;
    }
    uint16_t crc = 0;
    if (!meeso::parse_hex16(line.data() + star + 1, 4, &crc) || crc != meeso::crc16_ccitt(line.data(), star)) {
      ++bad_crc_lines;
      ADD_FAILURE() << "device line with a wrong crc: " << line;
      return;
    }
    const std::string body = line.substr(0, star);
    if (body.compare(0, 2, "T ") == 0) {
      Frame f;
      char lockbuf[4];
      (void)lockbuf;
      unsigned faults = 0;
      const int got = sscanf(body.c_str(), "T %u %u %lf %lf %lf %lf %d %lf %d %x %u", &f.seq, &f.tick, &f.bx,
                             &f.by, &f.theta, &f.freq, &f.lock, &f.v, &f.code, &faults, &f.tick_us);
      EXPECT_EQ(11, got) << body;
      f.faults = faults;
      frames.push_back(f);
    } else if (body.compare(0, 2, "! ") == 0) {
      events.push_back(body);
    } else {
      replies.push_back(body);
    }
  }
  std::string partial_;
};

// A dipole magnet turning in the sensor's X/Y plane, the sensor on the
// magnet's +x axis at distance d (Eq. 1 of the brief): B = k (2 cos th, -sin th)
// plus a static background. The in-plane field traces a 2:1 ellipse and turns
// opposite to the magnet, which the calibration must undo (mirror).
class DipoleSource : public meeso::FieldSource {
 public:
  DipoleSource() : k_ut(900.0), cx_ut(150.0), cy_ut(-80.0), theta0(0.0), f_hz(1.0), t_step_us(0), f2_hz(1.0) {}
  double angle_at(uint64_t t_us) const {
    const double t = static_cast<double>(t_us) * 1e-6;
    if (t_step_us == 0 || t_us < t_step_us) return theta0 + 2.0 * M_PI * f_hz * t;
    const double ts = static_cast<double>(t_step_us) * 1e-6;
    return theta0 + 2.0 * M_PI * (f_hz * ts + f2_hz * (t - ts));
  }
  void field_at(uint64_t t_us, float* b3) override {
    const double th = angle_at(t_us);
    b3[0] = static_cast<float>(cx_ut + k_ut * 2.0 * cos(th));
    b3[1] = static_cast<float>(cy_ut - k_ut * sin(th));
    b3[2] = 0.0f;
  }
  // Per-axis noise that gives about `deg` RMS of angle noise on this ellipse:
  // whitened, the tangential error is sigma * sqrt((sin^2/(2k)^2 + cos^2/k^2)),
  // whose mean square over a turn is sigma^2 (1/4 + 1) / (2 k^2).
  double noise_for_angle_deg(double deg) const {
    return deg * M_PI / 180.0 * k_ut / sqrt((0.25 + 1.0) / 2.0);
  }
  double k_ut, cx_ut, cy_ut, theta0, f_hz;
  uint64_t t_step_us;
  double f2_hz;
};

inline double wrap_pi_d(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

}  // namespace meeso_test

#endif  // MEESO_TESTS_VDUE_HARNESS_H
