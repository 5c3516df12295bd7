#include "scenario_board.h"

#include "fastmath.h"
#include "instr_counter.h"

namespace scenario {

namespace {

// splitmix-style 32-bit mixer: a pure function of its input, identical on
// every platform (integer ops only).
uint32_t mix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7FEB352Du;
  x ^= x >> 15;
  x *= 0x846CA68Bu;
  x ^= x >> 16;
  return x;
}

}  // namespace

void DipoleField::reset(uint32_t seed, float freq_hz, float noise_ut) {
  seed_ = seed;
  noise_ut_ = noise_ut;
  n_seg_ = 1;
  seg_[0].t0_us = 0;
  seg_[0].theta0_rad = 0.0f;
  seg_[0].freq_hz = freq_hz;
}

void DipoleField::set_freq(uint64_t t_us, float freq_hz) {
  if (n_seg_ >= kMaxSegments) return;
  seg_[n_seg_].t0_us = t_us;
  seg_[n_seg_].theta0_rad = theta_rad(t_us);
  seg_[n_seg_].freq_hz = freq_hz;
  ++n_seg_;
}

float DipoleField::theta_rad(uint64_t t_us) const {
  uint32_t i = n_seg_ - 1;
  while (i > 0 && t_us < seg_[i].t0_us) --i;
  const Segment& s = seg_[i];
  const uint64_t dt_us = t_us >= s.t0_us ? t_us - s.t0_us : 0;
  // Whole turns dropped in float before scaling by 2 pi keeps the angle
  // accurate; scenarios stay below 2^24 us per segment (exact in float).
  const float turns = s.freq_hz * (static_cast<float>(dt_us) * 1.0e-6f);
  const float frac = turns - static_cast<float>(static_cast<int32_t>(turns));
  return meeso::wrap_2pi(s.theta0_rad + frac * meeso::kTwoPi);
}

float DipoleField::noise(uint64_t t_us, uint32_t axis) const {
  // Irwin-Hall: the sum of four uniforms has variance 4/12; scaled to unit
  // variance it is close enough to Gaussian for sensor noise.
  const uint32_t base = mix32(seed_ ^ mix32(static_cast<uint32_t>(t_us) ^ (axis * 0x9E3779B9u)) ^
                              static_cast<uint32_t>(t_us >> 32));
  float sum = 0.0f;
  uint32_t h = base;
  for (int k = 0; k < 4; ++k) {
    h = mix32(h + 0x632BE5ABu);
    sum += static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
  }
  return (sum - 2.0f) * 1.7320508f * noise_ut_;
}

void DipoleField::field_at(uint64_t t_us, float* b3) {
  const float th = theta_rad(t_us);
  const float c = meeso::fast_cos(th);
  const float s = meeso::fast_sin(th);
  b3[0] = kCentreXUt + (kMxxUt * c + kMxyUt * s) + noise(t_us, 0);
  b3[1] = kCentreYUt + kMyyUt * s + noise(t_us, 1);
  b3[2] = kBzUt + noise(t_us, 2);
}

meeso::I2cStatus MeteredBus::transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                                      uint8_t rx_len) {
  const uint32_t t0 = instr::now();
  const meeso::I2cStatus s = inner_.transfer(addr7, tx, tx_len, rx, rx_len);
  excluded_units_ += instr::now() - t0;
  ++calls_;
  return s;
}

ScenarioBoard::ScenarioBoard(uint32_t seed)
    : bus_(&clock_),
      emul_(seed),
      metered_(bus_),
      tx_used_(0),
      tx_budget_(kLinkBytesPerTick),
      boot_id_(mix32(seed) ^ 0xB0071Du),
      amp_(false),
      reset_requested_(false) {
  // The scenario adds its own (platform-independent) noise to the field.
  emul_.set_noise_ut(0.0f);
  emul_.set_field_source(&field_);
  bus_.attach(meeso::Mlx90393Emul::kDefaultAddress, &emul_);
}

void ScenarioBoard::advance_tick() {
  clock_.advance_us(1000);
  tx_budget_ = kLinkBytesPerTick;
}

uint32_t ScenarioBoard::tx_space() {
  const uint32_t room = kTxCapture - tx_used_;
  return room < tx_budget_ ? room : tx_budget_;
}

uint32_t ScenarioBoard::tx_write(const uint8_t* data, uint32_t len) {
  const uint32_t room = tx_space();
  if (len > room) len = room;
  for (uint32_t i = 0; i < len; ++i) tx_[tx_used_ + i] = data[i];
  tx_used_ += len;
  tx_budget_ -= len;
  return len;
}

uint32_t ScenarioBoard::take_tx(const uint8_t** data) {
  *data = tx_;
  const uint32_t n = tx_used_;
  tx_used_ = 0;
  return n;
}

void ScenarioBoard::fault(int native_fault, bool active) {
  meeso::apply_native_fault(bus_, emul_, native_fault, active);
}

}  // namespace scenario
