#include "native_board.h"

namespace meeso {

namespace {
// splitmix64 finaliser: boot ids that look random but follow from the seed.
uint32_t mix_boot_id(uint64_t seed, uint32_t boot) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (static_cast<uint64_t>(boot) + 1u);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<uint32_t>(z >> 32);
}
}  // namespace

const float NativeBoard::kDefaultNoiseUt = 1.0f;

NativeBoard::NativeBoard(uint64_t seed)
    : bus_(&clock_),
      port_(bus_),
      master_(port_),
      sensor_(seed),
      loopback_(seed),
      seed_(seed),
      boots_(0),
      boot_id_(mix_boot_id(seed, 0)),
      bytes_per_tick_(0),
      budget_(0),
      host_reading_(true),
      amp_on_(false),
      amp_changes_(0),
      reset_requested_(false) {
  bus_.attach(Mlx90393Emul::kDefaultAddress, &sensor_);
  sensor_.set_noise_ut(kDefaultNoiseUt);
  master_.begin();
}

uint32_t NativeBoard::tx_write(const uint8_t* data, uint32_t len) {
  const uint32_t n = device_fifo_.write(data, len);
  move_bytes();
  return n;
}

uint32_t NativeBoard::link_bytes_per_s() {
  return bytes_per_tick_ == 0 ? kUnlimitedBytesPerS : bytes_per_tick_ * 1000u;
}

void NativeBoard::set_amp_enable(bool on) {
  if (on != amp_on_) ++amp_changes_;
  amp_on_ = on;
}

void NativeBoard::set_link(uint32_t bytes_per_tick, bool host_reading) {
  bytes_per_tick_ = bytes_per_tick;
  host_reading_ = host_reading;
  budget_ = bytes_per_tick;
  move_bytes();
}

void NativeBoard::begin_tick() { budget_ = bytes_per_tick_; }

void NativeBoard::move_bytes() {
  uint8_t chunk[128];
  for (;;) {
    // Board ring -> serial driver: as push_tx() does every loop() pass.
    uint32_t k = device_fifo_.size();
    if (k > driver_.space()) k = driver_.space();
    if (k > sizeof chunk) k = static_cast<uint32_t>(sizeof chunk);
    device_fifo_.read(chunk, k);
    driver_.write(chunk, k);
    // Serial driver -> host, as far as the link allows.
    uint32_t n = host_reading_ ? driver_.size() : 0;
    if (n > host_pipe_.space()) n = host_pipe_.space();
    if (bytes_per_tick_ != 0 && n > budget_) n = budget_;
    if (n > sizeof chunk) n = static_cast<uint32_t>(sizeof chunk);
    driver_.read(chunk, n);
    host_pipe_.write(chunk, n);
    if (bytes_per_tick_ != 0) budget_ -= n;
    if (k == 0 && n == 0) return;  // nothing moved: stalled or empty
  }
}

size_t NativeBoard::host_read(uint8_t* buf, size_t cap) {
  const uint32_t n = host_pipe_.read(buf, cap > kHostPipeBytes ? kHostPipeBytes : static_cast<uint32_t>(cap));
  move_bytes();  // room in the pipe lets the stalled FIFO drain
  return n;
}

bool NativeBoard::take_reset_request() {
  const bool r = reset_requested_;
  reset_requested_ = false;
  return r;
}

void NativeBoard::new_boot() {
  ++boots_;
  boot_id_ = mix_boot_id(seed_, boots_);
  device_fifo_.clear();
  driver_.clear();
  amp_on_ = false;
  reset_requested_ = false;
  master_.begin();
}

}  // namespace meeso
