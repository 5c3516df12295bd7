// libFuzzer target: the whole firmware (DC 2.5 V, so a wrong "on" is visible)
// with its MLX90393 behind a hostile bus. The input decides, transaction by
// transaction, whether the bus NAKs, times out or reports a bus error, whether
// the answer's status or data bytes are corrupted or replaced, and what the
// chip does meanwhile (power glitch, frozen data, another device, unplug, SDA
// held low as after a reset mid-read, a late tick). The bus recovery policy of
// the Due (src/due/i2c_master.h: bus clear after every timeout) sits between
// the driver and the hostile layer, as on the board.
//
// Invariants, checked every tick (abort on violation, so libFuzzer reports it):
//   - no tick does more than kMaxTransfersPerTick bus transactions (no hang,
//     the tick stays bounded whatever the bus answers);
//   - the commanded volts and the volts of the next DAC code are within +-3 V;
//   - a sensor fault active after a tick puts the 0 V code out at the next
//     edge, with the amplifier disabled;
//   - a sensor fault is raised within its deadline: no fresh sample (one whose
//     raw X/Y differ from the previous one) for longer than the driver's
//     stale bound plus kInitBudgetTicks means a sensor fault is active;
//   - once the bus and the chip behave again, the driver streams again with no
//     fault within kRecoveryTicks.
// Sanitizers (ASan, UBSan) catch memory and arithmetic faults on the way.
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include <new>

#include "../src/due/i2c_master.h"
#include "firmware.h"
#include "firmware_types.h"
#include "i2c_emul_bus.h"
#include "mlx90393_emul.h"
#include "native_board.h"

namespace {

const uint32_t kMaxTransfersPerTick = 8;
// Longest the driver can take from a (re)start to its first SM: EX+RT, the
// 2 ms reset wait, three init steps, up to kErrorLimit RS restarts of that.
const uint32_t kInitBudgetTicks = 40;
// Back-off (50 ms) + init + a few sample periods.
const uint32_t kRecoveryTicks = 120;

struct Input {
  const uint8_t* p;
  size_t n;
  size_t i;
  bool done() const { return i >= n; }
  uint8_t next() { return i < n ? p[i++] : 0; }
};

// Between the recovery policy and the emulated bus: the hostile part.
class HostilePort {
 public:
  HostilePort(meeso::I2cEmulBus& bus, meeso::Mlx90393Emul& chip, Input& in)
      : bus_(bus), chip_(chip), in_(in), attached_(true), transfers_(0), late_us_(0) {}

  meeso::I2cStatus raw_transfer(uint8_t addr7, const uint8_t* tx, uint8_t tx_len, uint8_t* rx,
                                uint8_t rx_len) {
    ++transfers_;
    if (!attached_) abort();  // the policy must re-attach before any transfer
    if (in_.done()) return bus_.transfer(addr7, tx, tx_len, rx, rx_len);
    const uint8_t op = in_.next();
    switch (op & 7u) {
      case 5:
        return meeso::I2cStatus::kNak;
      case 6:
        return meeso::I2cStatus::kTimeout;
      case 7:
        return meeso::I2cStatus::kBusError;
      default:
        break;
    }
    const meeso::I2cStatus s = bus_.transfer(addr7, tx, tx_len, rx, rx_len);
    if (s == meeso::I2cStatus::kOk && rx_len > 0) {
      switch ((op >> 3) & 3u) {
        case 1:
          rx[0] = static_cast<uint8_t>(rx[0] ^ in_.next());  // status bits
          break;
        case 2:
          for (uint8_t k = 0; k < rx_len; ++k) rx[k] = in_.next();  // another answer entirely
          break;
        case 3:
          if (rx_len > 1) {
            const uint8_t at = static_cast<uint8_t>(1u + in_.next() % (rx_len - 1u));
            rx[at] = static_cast<uint8_t>(rx[at] ^ in_.next());
          }
          break;
        default:
          break;
      }
    }
    switch (op >> 5) {
      case 1:
        chip_.set_fault(meeso::EmulFault::kSensorReset, true);
        break;
      case 2:
        chip_.set_fault(meeso::EmulFault::kStale, !chip_.stale());
        break;
      case 3:
        chip_.set_fault(meeso::EmulFault::kWrongId, !chip_.wrong_id());
        break;
      case 4:
        chip_.set_fault(meeso::EmulFault::kUnplug, chip_.powered());  // toggles power
        break;
      case 5:
        bus_.hold_sda_low(static_cast<uint8_t>(1u + in_.next() % 9u));
        break;
      case 6:
        late_us_ = static_cast<uint32_t>(in_.next()) * 3u;  // the next tick up to 0.77 ms late
        break;
      default:
        break;
    }
    return s;
  }
  void detach() { attached_ = false; }
  void attach() { attached_ = true; }
  meeso::due::I2cLines& lines() { return bus_; }

  uint32_t take_transfers() {
    const uint32_t n = transfers_;
    transfers_ = 0;
    return n;
  }
  uint32_t take_late_us() {
    const uint32_t d = late_us_;
    late_us_ = 0;
    return d;
  }

 private:
  meeso::I2cEmulBus& bus_;
  meeso::Mlx90393Emul& chip_;
  Input& in_;
  bool attached_;
  uint32_t transfers_;
  uint32_t late_us_;
};

class FuzzBoard : public meeso::NativeBoard {
 public:
  explicit FuzzBoard(Input& in) : port_(bus(), sensor(), in), master_(port_) { master_.begin(); }
  meeso::I2cBus& sensor_bus() override { return master_; }
  HostilePort& port() { return port_; }

 private:
  HostilePort port_;
  meeso::due::ClearingI2cMaster<HostilePort> master_;
};

alignas(FuzzBoard) unsigned char g_board[sizeof(FuzzBoard)];
alignas(meeso::Firmware) unsigned char g_fw[sizeof(meeso::Firmware)];

struct Watch {
  uint32_t ticks = 0;
  uint32_t last_fresh_tick = 0;
  uint32_t samples = 0;
  int16_t raw_x = 0;
  int16_t raw_y = 0;
  bool have_raw = false;
  bool fault_before = false;
};

void send(meeso::Firmware& fw, const char* line) {
  for (const char* c = line; *c != 0; ++c) fw.rx_push(static_cast<uint8_t>(*c));
}

void one_tick(FuzzBoard& board, meeso::Firmware& fw, Watch& w, double* theta) {
  *theta += 2.0 * M_PI * 1.3 / 1000.0;
  const uint64_t now = board.clock().now_us();
  board.sensor().set_field_ut(now + 1000u, static_cast<float>(150.0 + 1400.0 * cos(*theta)),
                              static_cast<float>(-80.0 - 1700.0 * sin(*theta)), 0.0f);
  board.clock().advance_us(1000u + board.port().take_late_us());
  board.begin_tick();
  const uint16_t edge_code = fw.next_dac_code();
  if (w.fault_before) {
    // The tick that saw the fault computed the 0 V code for this edge.
    const float v0 = fw.v_out_for(edge_code);
    if (!(v0 > -0.01f && v0 < 0.01f)) abort();
    if (board.amp_enable()) abort();
  }
  fw.tick();
  if (board.port().take_transfers() > kMaxTransfersPerTick) abort();
  fw.service();
  board.move_bytes();
  uint8_t sink[2048];
  while (board.host_read(sink, sizeof sink) > 0) {
  }
  ++w.ticks;

  const float v = fw.v_out_for(fw.next_dac_code());
  if (!(v >= -3.0f && v <= 3.0f)) abort();
  const float vc = fw.v_cmd_v();
  if (!(vc >= -3.0f && vc <= 3.0f)) abort();

  if (fw.samples() != w.samples) {
    w.samples = fw.samples();
    const meeso::FieldSample& s = fw.last_sample();
    if (!w.have_raw || s.raw_x != w.raw_x || s.raw_y != w.raw_y) w.last_fresh_tick = w.ticks;
    w.have_raw = true;
    w.raw_x = s.raw_x;
    w.raw_y = s.raw_y;
  }
  const bool fault = (fw.faults_active() & meeso::kSensorFaultMask) != 0;
  const uint32_t stale_ticks = fw.driver().stale_limit_us() / 1000u;
  if (!fault && w.ticks - w.last_fresh_tick > stale_ticks + kInitBudgetTicks) abort();
  w.fault_before = fault;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in = {data, size, 0};
  FuzzBoard* board = new (g_board) FuzzBoard(in);
  meeso::Firmware* fw = new (g_fw) meeso::Firmware(*board);
  fw->begin();
  Watch w;
  double theta = 0.0;
  send(*fw, "dc 2.5\n");
  // The hostile part: as long as there is input, at most 1500 ticks.
  while (!in.done() && w.ticks < 1500) one_tick(*board, *fw, w, &theta);
  // The bus and the chip behave again: the driver must come back.
  in.i = in.n;
  board->sensor().set_fault(meeso::EmulFault::kStale, false);
  board->sensor().set_fault(meeso::EmulFault::kWrongId, false);
  board->sensor().set_fault(meeso::EmulFault::kUnplug, false);
  // Done as soon as it streams, fault-free, with a fresh sample since the bus
  // healed (most inputs recover in a few ticks; the bound is the invariant).
  const uint32_t healed_tick = w.ticks;
  uint32_t waited = 0;
  for (;;) {
    const bool fault = (fw->faults_active() & meeso::kSensorFaultMask) != 0;
    if (fw->driver().streaming() && !fault && w.last_fresh_tick > healed_tick) break;
    if (waited++ == kRecoveryTicks) abort();
    one_tick(*board, *fw, w, &theta);
  }
  fw->~Firmware();
  board->~FuzzBoard();
  return 0;
}
