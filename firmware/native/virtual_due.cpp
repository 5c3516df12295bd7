#include "virtual_due.h"

#include "../src/due/reset_gate.h"

namespace meeso {

VirtualDue::VirtualDue(uint64_t seed)
    : board_(seed), fw_(board_), dac_code_(0), resets_(0), reset_pending_(false), reset_wait_ticks_(0) {
  // The DAC holds the boot (0 V) code before the first edge, as the Due's
  // setup() writes it before starting the tick.
  dac_code_ = fw_.next_dac_code();
}

void VirtualDue::after_service_() {
  board_.move_bytes();
  if (board_.take_reset_request()) {
    reset_pending_ = true;
    reset_wait_ticks_ = 0;
  }
  if (!reset_pending_) return;
  // The rule the Due board layer applies (src/due/reset_gate.h): the reply
  // must have left the serial driver too, not only the board's ring.
  due::TxDrainState s;
  s.ring_empty = board_.device_pending() == 0;
  s.uart_sent = board_.driver_pending() == 0;
  s.usb_sent = true;  // the native link has one driver stage, modelled as the UART's
  if (due::reset_may_fire(s, reset_wait_ticks_ * kTickUs)) reset();
}

void VirtualDue::step() {
  if (reset_pending_) ++reset_wait_ticks_;
  board_.clock().advance_us(kTickUs);
  board_.begin_tick();
  dac_code_ = fw_.next_dac_code();  // the edge
  board_.loopback().set_output(dac_code_, board_.amp_enable());
  fw_.tick();
  fw_.service();
  after_service_();
}

void VirtualDue::step(uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) step();
}

void VirtualDue::service() {
  fw_.service();
  after_service_();
}

void VirtualDue::reset() {
  ++resets_;
  reset_pending_ = false;
  board_.new_boot();
  fw_.begin();
  dac_code_ = fw_.next_dac_code();
  board_.loopback().set_output(dac_code_, false);
}

void VirtualDue::set_field_ut(float bx_ut, float by_ut, float bz_ut) {
  // Stamped at the end of the coming tick: the sensor reads during that tick
  // about field moments up to its end, so the emulator interpolates between
  // known points instead of holding the last one (a ~0.4 ms lag).
  board_.sensor().set_field_ut(now_us() + kTickUs, bx_ut, by_ut, bz_ut);
}

size_t VirtualDue::rx_write(const uint8_t* data, size_t n) {
  // Every byte is offered, as bytes arriving on a port without flow control: a
  // refused byte is lost and counted in rx_drops. A host modelling the
  // flow-controlled USB port offers only rx_space() bytes.
  size_t accepted = 0;
  for (size_t i = 0; i < n; ++i) {
    if (fw_.rx_push(data[i])) ++accepted;
  }
  return accepted;
}

size_t VirtualDue::tx_read(uint8_t* buf, size_t cap) { return board_.host_read(buf, cap); }

}  // namespace meeso
