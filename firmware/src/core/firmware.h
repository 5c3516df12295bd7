// The whole portable firmware behind two entry points.
//
//   tick()    : hard real-time, once per 1 ms tick, right after the board has
//               written the previous tick's DAC code at the edge. Bounded work:
//               one sensor-driver step, the phase tracker, the voltage law, the
//               output stage and the supervisor; it leaves the DAC code for the
//               next edge in next_dac_code(). On the Due it runs in the TC3 ISR.
//   service() : background (the Due's loop()). Consumes host bytes, executes at
//               most one command line per call, formats telemetry snapshots into
//               the host link without ever blocking. Configuration changes reach
//               the tick through a single-slot mailbox that tick() applies at its
//               start, so a command never tears the tick's view of the config.
//
// No heap, no exceptions, no RTTI: every buffer is a member with a fixed size.
#ifndef MEESO_CORE_FIRMWARE_H
#define MEESO_CORE_FIRMWARE_H

#include <stdint.h>

#include "board.h"
#include "cal_persist.h"
#include "config.h"
#include "firmware_types.h"
// The composition holds the parts by value (no heap). They include
// firmware_types.h, never this header, so there is no include cycle.
#include "line_reader.h"
#include "loopback.h"
#include "mlx90393_driver.h"
#include "output_stage.h"
#include "phase_tracker.h"
#include "protocol.h"
#include "supervisor.h"
#include "table_store.h"
#include "telemetry.h"
#include "voltage_laws.h"

namespace meeso {

class Firmware : private CommandTarget {
 public:
  static const uint32_t kRxBufferBytes = 256;  // power of two

  explicit Firmware(Board& board);

  // Boot: mode OFF, the 0 V code for the first edge, amplifier line off, the
  // boot banner queued for the link.
  void begin();
  // Hard real-time, once per tick (see the top of this file).
  void tick();
  // Background: at most one command line per call, telemetry, events.
  void service();
  // A byte from the host; false when the RX buffer is full (the byte is lost and counted).
  bool rx_push(uint8_t byte);
  // Bytes rx_push() takes now: a board with a flow-controlled port (native USB
  // NAKs the host) reads no more than this, so nothing is dropped.
  uint32_t rx_space() const { return kRxBufferBytes - (rx_head_ - rx_tail_); }

  uint16_t next_dac_code() const { return next_code_; }
  float v_cmd_v() const { return v_cmd_v_; }
  float v_out_for(uint16_t code) const { return output_.volts_for(code); }

  // Read-only state (the tick's view).
  float theta_rad() const { return theta_edge_rad_; }
  float freq_hz() const { return tracker_.freq_hz(); }
  LockState lock() const { return tracker_.lock(); }
  uint32_t faults_active() const { return supervisor_.active(); }
  uint32_t faults_latched() const { return supervisor_.latched(); }
  uint32_t overruns() const { return supervisor_.overruns(); }
  uint32_t tele_drops() const { return telemetry_.drops(); }
  uint32_t tele_frames() const { return telemetry_.generated(); }
  uint32_t rx_drops() const { return rx_drops_; }
  uint32_t samples() const { return driver_.samples(); }
  uint32_t ticks() const { return tick_count_; }
  const FieldSample& last_sample() const { return last_; }
  float bx_ut() const { return last_.bx_ut; }
  float by_ut() const { return last_.by_ut; }
  bool amp_enabled() const { return amp_on_; }
  const Config& config() const { return cfg_; }
  bool echo_on() const { return accepted_.term.echo != 0; }  // term.echo as the background has it
  bool change_waiting() const { return mailbox_full_; }
  const Mlx90393Driver& driver() const { return driver_; }
  const PhaseTracker& tracker() const { return tracker_; }
  const TableStore& table_store() const { return tables_; }

 private:
  // CommandTarget (used by the protocol in service()).
  const Config& accepted_config() const;
  bool change_pending() const { return mailbox_full_; }
  void post_change(const Config& cfg, bool clear_latched);
  void status(StatusView* out) const;
  uint32_t boot_id() const { return boot_id_; }
  const char* port_name() const { return port_name_; }
  uint32_t link_bytes_per_s() const { return board_.link_bytes_per_s(); }
  void reset_after_reply() { reset_after_tx_ = true; }
  TableStore& tables() { return tables_; }
  CalState cal_state() const { return cal_state_; }
  CalSaveResult save_cal() { return cal_save(board_.cal_flash(), accepted_, &cal_state_); }
  bool loopback(LoopbackBlock* out) const { return loopback_.latest(out); }

  void adopt_(const Config& next, bool clear_latched);
  // The steps of tick(), in order.
  void adopt_pending_();
  bool read_sensor_(uint64_t now_us);  // true: a fresh sample arrived
  void predict_angle_(uint64_t now_us);
  bool supervise_(uint64_t now_us, uint32_t last_tick_us);  // true: the output may be energised
  float evaluate_law_(bool fresh, uint64_t now_us);
  void drive_output_(float volts, bool energise);
  void queue_telemetry_(uint32_t last_tick_us);
  static uint32_t latency_us_for_(const Config& c);
  bool flush_tx_();          // true when nothing is left to send
  bool queue_line_();        // hands line_ to the link or keeps it pending
  void queue_event_();       // boot banner / fault events into line_
  void handle_rx_();
  void echo_(uint8_t byte, size_t pending_before);

  Board& board_;
  Mlx90393Driver driver_;
  PhaseTracker tracker_;
  VoltageLaws laws_;
  TableStore tables_;  // the TABLE law's two buffers (service uploads, the tick switches)
  OutputStage output_;
  LoopbackMeter loopback_;  // the output read-back, summed by the tick
  Supervisor supervisor_;
  TelemetryQueue telemetry_;
  LineReader reader_;
  bool echo_prev_cr_;  // term.echo: the last byte was '\r' (its '\n' is echoed with it)

  Config cfg_;       // the tick's configuration
  Config accepted_;  // service's view: cfg_ plus the change it posted
  Config mailbox_;
  volatile bool mailbox_full_;
  volatile bool mailbox_clear_;
  bool mailbox_out_;            // the change carries a new output calibration...
  OutputStage staged_output_;   // ...already configured here by service()
  Mlx90393Driver::Plan staged_sensor_;  // the sensor plan for the pending change (service())
  volatile uint32_t forced_off_;  // tick -> service: host timeout switched the mode OFF
  uint32_t forced_off_seen_;
  volatile uint32_t host_seen_;   // service -> tick: a valid line arrived
  uint32_t host_seen_ack_;
  uint64_t last_host_us_;
  uint32_t latency_us_;  // phase.latency_ms in us, from the adopted config
  CalState cal_state_;   // where the calibration came from (boot) / the last save

  FieldSample last_;
  bool have_sample_;
  uint16_t next_code_;
  float v_cmd_v_;
  float theta_edge_rad_;
  bool amp_on_;
  uint32_t tick_count_;
  uint16_t tele_countdown_;
  volatile uint32_t faults_for_events_;

  uint8_t rx_[kRxBufferBytes];
  volatile uint32_t rx_head_;
  volatile uint32_t rx_tail_;
  volatile uint32_t rx_drops_;

  char line_[kMaxReplyLen + 1];  // the line being sent (reply, event or frame)
  uint32_t line_len_;
  uint32_t line_sent_;
  bool banner_pending_;
  uint32_t reported_faults_;
  bool reset_after_tx_;
  uint32_t boot_id_;
  const char* port_name_;
};

}  // namespace meeso

#endif  // MEESO_CORE_FIRMWARE_H
