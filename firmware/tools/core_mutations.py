"""Planted bugs in the portable firmware core, each with the tests expected to catch it.

Each mutation names a file under firmware/, an exact piece of its text (`find`), what to put
there instead (`replace`) and how often `find` must occur (`count`, all replaced). Code is
found by text, never by line number, so the list survives refactors; when a refactor removes
a pattern, mutate_core.py stops with "pattern not found" and the entry must be updated.
`tests` is a GoogleTest filter: the mutation counts as killed only when these tests fail.
`bug` says which realistic mistake the mutation stands for. An `equivalent` mutation changes
no behaviour (a second guard covers the first): it is applied to check that claim, not scored.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Mutation:
    id: str
    file: str
    find: str
    replace: str
    tests: str
    bug: str
    count: int = 1
    # Why no test can catch it (the behaviour is unchanged), when that is so: the run
    # then expects it to survive and leaves it out of the score.
    equivalent: str = ""


PT = "src/core/phase_tracker.cpp"
OS = "src/core/output_stage.cpp"
SUP = "src/core/supervisor.cpp"
VL = "src/core/voltage_laws.cpp"
PAR = "src/core/params.cpp"
PROTO = "src/core/protocol.cpp"
DRV = "src/core/mlx90393_driver.cpp"
CAL = "src/core/field_calibration.cpp"
LR = "src/core/line_reader.cpp"
TEL = "src/core/telemetry.cpp"
# The generated contract header: a wrong row there is a wrong contract.toml row.
GEN = "src/core/contract_gen.h"
FW = "src/core/firmware.cpp"
STORE = "src/core/cal_store.cpp"
PERSIST = "src/core/cal_persist.cpp"

TRACKER_TESTS = "PhaseTracker.*:PaperRates/*:Steps/*"

MUTATIONS: list[Mutation] = [
    # ------------------------------------------------------------ phase tracker ---
    Mutation(
        "pt-lock-on-unlock-threshold",
        PT,
        "} else if (n_ >= kLockSamples && res_abs_ < kLockAbsBam) {",
        "} else if (n_ >= kLockSamples && res_abs_ < kUnlockAbsBam) {",
        "PhaseTracker.NeverLocksAtTwentyDegreesRmsAngleNoise:"
        "PhaseTracker.LockNeverFlapsAndStartsOnASmallResidual",
        "lock entered on the loose (unlock) threshold: no hysteresis, locks and flaps at high "
        "noise",
    ),
    Mutation(
        "pt-lock-memory-off-by-one",
        PT,
        "} else if (n_ >= kLockSamples && res_abs_ < kLockAbsBam) {",
        "} else if (n_ >= 4 && res_abs_ < kLockAbsBam) {",
        TRACKER_TESTS,
        "lock after a handful of samples, before the line fit has any memory",
    ),
    Mutation(
        "pt-unlock-never",
        PT,
        "if (res_abs_ > kUnlockAbsBam) {",
        "if (res_abs_ > 0xffffffffu) {",
        "PhaseTracker.UnlocksOnPersistentlyLargeResidual",
        "the lock is never dropped on a large residual (garbage angles keep driving the IPMC)",
    ),
    Mutation(
        "pt-no-sample-timeout",
        PT,
        "if (now_us > t_ref_us_ && now_us - t_ref_us_ > kSampleTimeoutUs) reset();",
        "if (now_us > t_ref_us_ && now_us - t_ref_us_ > 100u * kSampleTimeoutUs) reset();",
        "PhaseTracker.UnlocksWhenSamplesStopAndRelocksWhenTheyReturn",
        "samples stop (sensor fault) but the tracker stays locked for seconds",
    ),
    Mutation(
        "pt-no-residual-clamp",
        PT,
        "if (ru > kResidualClampBam) ru = kResidualClampBam;",
        "if (ru > kResidualClampBam) ru = ru;",
        "PhaseTracker.LockedEstimateShrugsOffSingleOutliers",
        "one wild sample while locked moves the estimate by its whole residual",
    ),
    Mutation(
        "pt-residual-sign",
        PT,
        "int32_t r = static_cast<int32_t>(meas - predicted);",
        "int32_t r = static_cast<int32_t>(predicted - meas);",
        TRACKER_TESTS,
        "residual sign flipped: the filter corrects away from the measurement",
    ),
    Mutation(
        "pt-no-boost",
        PT,
        "if (bias > kBiasBam && n_ > kBoostSamples + 16) {",
        "if (bias > 16 * kBiasBam && n_ > kBoostSamples + 16) {",
        TRACKER_TESTS,
        "the rate-change detector never fires: re-lock after a speed step takes many turns",
    ),
    Mutation(
        "pt-predict-no-rate",
        PT,
        "return advance(theta_ref_, omega_q8_, elapsed_us(t_us, t_ref_us_));",
        "return advance(theta_ref_, omega_q8_, 0);",
        TRACKER_TESTS,
        "prediction ignores the time since the last sample (no extrapolation to the DAC edge)",
    ),
    Mutation(
        "pt-gain-index",
        PT,
        "theta_ref_ = predicted + static_cast<uint32_t>(mul_q30(kAlpha[n_], ru));",
        "theta_ref_ = predicted + static_cast<uint32_t>(mul_q30(kAlpha[n_ - 1], ru));",
        "PhaseTracker.GainTableIndexIsTheMemoryLength",
        "the angle gain of memory n - 1 used at memory n (an off-by-one in the table index)",
    ),
    # ------------------------------------------------------------- output stage ---
    Mutation(
        "os-no-limit-clamp",
        OS,
        "v = (bits >> 31) ? -limit_v_ : limit_v_;",
        "v = volts;",
        "OutputStage.*",
        "volts beyond the limit passed on unclamped",
        equivalent="the code is clamped to [lo_code, hi_code] right after, the codes within the "
        "limit: the same code comes out for any volts",
    ),
    Mutation(
        "os-code-clamp-removed",
        OS,
        "if (code > hi_code_) code = hi_code_;",
        "",
        "OutputStage.*",
        "the code clamp dropped: rounding to the nearest code may land above the limit",
    ),
    Mutation(
        "os-nan-not-zero",
        OS,
        "if (mag > 0x7f800000u) {\n    v = 0.0f;",
        "if (mag > 0x7f800000u) {\n    v = limit_v_;",
        "OutputStage.*",
        "a NaN command goes to the limit instead of 0 V",
    ),
    Mutation(
        "os-hard-limit-ignored",
        OS,
        "limit_v_ = c.limit_v < kHardLimitV ? c.limit_v : kHardLimitV;",
        "limit_v_ = c.limit_v;",
        "OutputStage.*",
        "out.limit_v above the 3 V hard limit accepted",
    ),
    Mutation(
        "os-code-range-not-trimmed",
        OS,
        "while (hi >= lo && abs_f(volts_for(static_cast<uint16_t>(hi))) > limit_v_) --hi;",
        "",
        "OutputStage.*",
        "the highest code's volts may exceed the limit by float rounding",
    ),
    Mutation(
        "os-bad-cal-accepted",
        OS,
        "if (c.cal_code_a == c.cal_code_b) return false;",
        "",
        "OutputStage.*:Params.*",
        "an output calibration with two equal codes (infinite slope) accepted",
        equivalent="equal codes give an infinite or NaN slope, which the slope bounds check "
        "refuses two lines later",
    ),
    Mutation(
        "os-zero-unreachable-accepted",
        OS,
        "return lo <= half && hi >= -half;",
        "return true;",
        "OutputStage.*",
        "a calibration whose DAC range cannot reach 0 V accepted",
    ),
    Mutation(
        "os-rounding",
        OS,
        "int32_t code = static_cast<int32_t>(code_f + 1.5f) - 1;",
        "int32_t code = static_cast<int32_t>(code_f + 1.0f) - 1;",
        "OutputStage.*",
        "codes truncated instead of rounded to the nearest",
    ),
    # --------------------------------------------------------------- supervisor ---
    Mutation(
        "sup-sensor-faults-ignored",
        SUP,
        "energised_ = cfg.mode != Mode::kOff && (a & (kSensorFaultMask | kFaultHostTimeout)) == 0;",
        "energised_ = cfg.mode != Mode::kOff && (a & kFaultHostTimeout) == 0;",
        "Supervisor.*",
        "a sensor fault does not force 0 V",
    ),
    Mutation(
        "sup-host-timeout-off-by-1000",
        SUP,
        "if (silent_us > static_cast<uint64_t>(cfg.sup.host_timeout_ms) * 1000u) {",
        "if (silent_us > static_cast<uint64_t>(cfg.sup.host_timeout_ms)) {",
        "Supervisor.*",
        "the host timeout read as microseconds",
    ),
    Mutation(
        "sup-not-latched",
        SUP,
        "latched_ |= a;",
        "latched_ = a;",
        "Supervisor.*",
        "faults not latched (a past fault disappears from status)",
    ),
    Mutation(
        "sup-raised-wrong",
        SUP,
        "raised_ = a & ~active_;",
        "raised_ = a;",
        "Supervisor.*",
        "an active fault reported as newly raised every tick",
    ),
    # ------------------------------------------------------------- voltage laws ---
    Mutation(
        "vl-sine-phase-sign",
        VL,
        "uint32_t x = rad_to_bam(in.theta_rad) +\n"
        "                   phase_bam_(cfg.law.sine_phase_deg,",
        "uint32_t x = rad_to_bam(in.theta_rad) -\n"
        "                   phase_bam_(cfg.law.sine_phase_deg,",
        "VoltageLaws.*:SystemPhase.*",
        "Eq. 10 with theta - phi",
    ),
    Mutation(
        "vl-square-phase-sign",
        VL,
        "uint32_t x = rad_to_bam(in.theta_rad) +\n"
        "                   phase_bam_(cfg.law.square_phase_deg,",
        "uint32_t x = rad_to_bam(in.theta_rad) -\n"
        "                   phase_bam_(cfg.law.square_phase_deg,",
        "VoltageLaws.*:SystemPhase.*",
        "Eq. 11 with theta - phi",
    ),
    Mutation(
        "vl-sine-unlocked-drives",
        VL,
        "if (!in.locked) return 0.0f;\n      uint32_t x = rad_to_bam(in.theta_rad) +\n"
        "                   phase_bam_(cfg.law.sine_phase_deg,",
        "uint32_t x = rad_to_bam(in.theta_rad) +\n"
        "                   phase_bam_(cfg.law.sine_phase_deg,",
        "VoltageLaws.*",
        "SINE drives the IPMC before the tracker is locked",
    ),
    Mutation(
        "vl-sine-offset-dropped",
        VL,
        "return cfg.law.sine_amplitude_v * s + cfg.law.sine_offset_v;",
        "return cfg.law.sine_amplitude_v * s;",
        "VoltageLaws.*",
        "the sine's offset ignored",
    ),
    Mutation(
        "vl-duty-full-ignored",
        VL,
        "return duty_full_ || x < duty_bam_ ? cfg.law.square_amplitude_v : 0.0f;",
        "return x < duty_bam_ ? cfg.law.square_amplitude_v : 0.0f;",
        "VoltageLaws.*",
        "duty 1 gives 0 V instead of always high",
    ),
    Mutation(
        "vl-delay-invert-ignored",
        VL,
        "if (cfg.law.delay_invert) out = !out;",
        "",
        "VoltageLaws.*",
        "delay.invert has no effect",
    ),
    Mutation(
        "vl-delay-off-by-one",
        VL,
        "static_cast<uint16_t>(head_ >= k ? head_ - k : head_ + kDelayMaxSamples - k);",
        "static_cast<uint16_t>(head_ > k ? head_ - k - 1 : head_ + kDelayMaxSamples - k - 1);",
        "BitDelayLine.*:VoltageLaws.*",
        "the delay line returns the bit k + 1 samples back",
    ),
    Mutation(
        "vl-delay-no-subtick-edge",
        VL,
        "line_.set_recent(n, b2);",
        "",
        "VoltageLaws.*:SystemPhase.*",
        "DELAY edges only at sample times, not placed between samples (up to 2 ticks late)",
    ),
    Mutation(
        "vl-delay-threshold-axis",
        VL,
        "const float mid = cfg.law.delay_axis == 0 ? cfg.cal.offset_x_ut : cfg.cal.offset_y_ut;",
        "const float mid = cfg.law.delay_axis == 0 ? cfg.cal.offset_y_ut : cfg.cal.offset_x_ut;",
        "VoltageLaws.*:SystemPhase.*",
        "DELAY thresholds an axis at the other axis's midpoint",
    ),
    # --------------------------------------------------------------- parameters ---
    Mutation(
        "par-range-inclusive-broken",
        PAR,
        "if (!(f >= d.min && f <= d.max)) return ErrorCode::kRange;",
        "if (!(f > d.min && f < d.max)) return ErrorCode::kRange;",
        "Params.*",
        "the documented end points of a range refused",
    ),
    Mutation(
        "par-nan-accepted",
        PAR,
        "if (!(f >= d.min && f <= d.max)) return ErrorCode::kRange;",
        "if (f < d.min || f > d.max) return ErrorCode::kRange;",
        "Params.*",
        "NaN passes the range check",
        equivalent="parse_float never returns NaN (it needs a digit; 'nan' is not a number "
        "to it), and the range check sees only parsed text",
    ),
    Mutation(
        "par-dc-range",
        GEN,
        'X("dc.voltage_v", kFloat, "V", -3.0f, 3.0f,',
        'X("dc.voltage_v", kFloat, "V", -3.5f, 3.5f,',
        "Params.*:Protocol.*",
        "dc.voltage_v accepts more than 3 V",
    ),
    Mutation(
        "par-outcal-writable",
        PAR,
        "if (d.readonly) return ErrorCode::kReadonly;",
        "",
        "Params.*:Protocol.*",
        "out.cal_* writable one point at a time with `set`",
    ),
    Mutation(
        "par-int-range",
        PAR,
        "if (v < static_cast<int32_t>(d.min) || v > static_cast<int32_t>(d.max)) return",
        "if (v < static_cast<int32_t>(d.min)) return",
        "Params.*",
        "integer parameters accept values above their maximum",
    ),
    Mutation(
        "par-square-default-phase",
        GEN,
        "law.square_phase_deg, false, 270.0f, 270.0f,",
        "law.square_phase_deg, false, 90.0f, 90.0f,",
        "Params.*",
        "the default square phase is not the paper's 3 pi / 2",
    ),
    # ----------------------------------------------------------------- protocol ---
    Mutation(
        "proto-crc-not-checked",
        PROTO,
        "if (crc16_ccitt(line, crc_at) != want) return FrameStatus::kBadCrc;",
        "",
        "Protocol.*",
        "a line with a wrong CRC executed",
    ),
    Mutation(
        "proto-busy-not-refused",
        PROTO,
        "if (!t.change_pending()) return false;",
        "return false;",
        "Protocol.*",
        "a second change accepted while the first is still in the mailbox (the first is lost)",
    ),
    Mutation(
        "proto-candidate-unchecked",
        PROTO,
        "if (!apply_param(r, &cand, tok[1].p, tok[1].n, tok[2].p, tok[2].n, limits_for(t))) "
        "return;\n  if (!check_candidate(r, cand)) return;",
        "if (!apply_param(r, &cand, tok[1].p, tok[1].n, tok[2].p, tok[2].n, limits_for(t))) "
        "return;",
        "Protocol.*",
        "`set` applies an illegal sensor configuration (osr/dig_filt pair)",
    ),
    Mutation(
        "proto-off-with-args",
        PROTO,
        "if (kModes[i].mode == Mode::kOff && n > 1) {",
        "if (kModes[i].mode == Mode::kOff && n > 99) {",
        "Protocol.*",
        "`off` with arguments accepted silently",
    ),
    # ------------------------------------------------------------ sensor driver ---
    Mutation(
        "drv-stale-boundary",
        DRV,
        "now_us - age_ref_us_ > stale_limit_us()) {",
        "now_us - age_ref_us_ >= stale_limit_us()) {",
        "MlxDriverFault.StaleFaultIsRaisedExactlyOneTickPastTheLimit",
        "stale limit one tick early ('>=' for '>')",
    ),
    Mutation(
        "drv-stale-late",
        DRV,
        "now_us - age_ref_us_ > stale_limit_us()) {",
        "now_us - age_ref_us_ > stale_limit_us() + 1000u) {",
        "MlxDriverFault.StaleFaultIsRaisedExactlyOneTickPastTheLimit",
        "stale limit one tick late",
    ),
    Mutation(
        "drv-frozen-counts-as-fresh",
        DRV,
        "const bool fresh = !have_last_raw_ || x != last_raw_x_ || y != last_raw_y_;",
        "const bool fresh = true;",
        "MlxDriverFault.*",
        "frozen data count as fresh: a stuck converter is never reported",
    ),
    Mutation(
        "drv-nak-as-timeout",
        DRV,
        "fail(st == I2cStatus::kNak ? kFaultSensorNak : kFaultSensorTimeout);",
        "fail(kFaultSensorTimeout);",
        "MlxDriverFault.*:All/MlxDriverBusFault.*",
        "a NAK reported as a bus timeout",
    ),
    Mutation(
        "drv-error-limit",
        DRV,
        "if (++errors_in_row_ >= kErrorLimit) {",
        "if (++errors_in_row_ >= 100 * kErrorLimit) {",
        "MlxDriverFault.*:MlxRobust.*",
        "persistent chip errors never become a fault",
    ),
    Mutation(
        "drv-no-retry-wait",
        DRV,
        "if (now_us - fault_us_ < kRetryUs) return false;",
        "",
        "MlxDriverFault.*:MlxRobust.*:All/MlxDriverBusFault.*",
        "a failed sensor is re-initialised every tick instead of every 50 ms",
    ),
    Mutation(
        "drv-stale-floor",
        DRV,
        "return limit > floor_us ? limit : floor_us;",
        "return limit;",
        "MlxDriverPacing.*",
        "slow sensor settings (a period beyond the stale limit) fault as stale",
    ),
    # -------------------------------------------------------- field calibration ---
    Mutation(
        "cal-zero-ignored",
        CAL,
        "return whitened_bam(cal, bx_ut, by_ut) + rad_to_bam(cal.zero_rad);",
        "return whitened_bam(cal, bx_ut, by_ut);",
        "FieldCalibration.*",
        "cal.zero_rad ignored",
    ),
    Mutation(
        "cal-mirror-ignored",
        CAL,
        "wyx = -wyx;\n    wyy = -wyy;",
        "",
        "FieldCalibration.*",
        "a mirrored sensor (opposite sense) not flipped",
    ),
    Mutation(
        "cal-cross-term",
        CAL,
        "float vx = cal.w_xx * dx + cal.w_xy * dy;\n  float vy = cal.w_yx * dx + cal.w_yy * dy;\n"
        "  return atan2_bam(vy, vx);",
        "float vx = cal.w_xx * dx + cal.w_yx * dy;\n  float vy = cal.w_xy * dx + cal.w_yy * dy;\n"
        "  return atan2_bam(vy, vx);",
        "FieldCalibration.*",
        "the whitening matrix applied transposed",
    ),
    # -------------------------------------------------------- line reader, telemetry -
    Mutation(
        "lr-overflow-not-reported",
        LR,
        "if (was_overflow) return LineEvent::kTooLong;",
        "",
        "LineReader.*",
        "an over-long line executed truncated instead of refused",
    ),
    Mutation(
        "lr-crlf-double",
        LR,
        "if (byte == '\\n' && skip_lf_) {",
        "if (byte == '\\n' && skip_lf_ && false) {",
        "LineReader.*",
        "CR LF seen as two line ends",
        equivalent="the LF then ends an empty line, and an empty line gives no event",
    ),
    Mutation(
        "lr-max-length-off-by-one",
        LR,
        "if (len_ >= kMaxLineLen) {",
        "if (len_ > kMaxLineLen) {",
        "LineReader.*",
        "a line one byte over the maximum accepted (and its NUL written past the buffer)",
    ),
    Mutation(
        "tel-queue-overwrites",
        TEL,
        "if (head - tail_ >= kDepth) {",
        "if (head - tail_ > kDepth) {",
        "Telemetry.*",
        "a full telemetry queue overwrites the oldest frame instead of dropping and counting",
    ),
    Mutation(
        "tel-seq-not-counting-drops",
        TEL,
        "const uint32_t seq = seq_;\n  seq_ = seq + 1u;",
        "const uint32_t seq = seq_;",
        "Telemetry.*",
        "seq does not advance for frames the queue dropped (losses undetectable)",
    ),
    # ------------------------------------------------------------------ firmware ---
    Mutation(
        "fw-host-timeout-keeps-mode",
        FW,
        "cfg_.mode = Mode::kOff;  // host gone",
        "// host gone",
        "Firmware.*",
        "a host timeout forces 0 V but leaves the mode on (output back the moment it clears)",
    ),
    Mutation(
        "fw-off-not-zero",
        FW,
        "if (!on) volts = 0.0f;",
        "",
        "Firmware.*",
        "the supervisor's 'off' does not zero the law's volts",
    ),
    Mutation(
        "fw-cal-change-keeps-lock",
        FW,
        "tracker_.reset();  // a new calibration moves theta",
        "// a new calibration moves theta",
        "Firmware.*:SystemPhase.*",
        "a new calibration keeps the old lock (theta jumps while SQUARE drives)",
    ),
    # ------------------------------------------------------- stored calibration ---
    Mutation(
        "cal-save-in-place",
        STORE,
        "const uint8_t target = newest == 0 ? 1 : 0;",
        "const uint8_t target = newest == 1 ? 1 : 0;",
        "CalStore.*:CalBoot.*",
        "a save overwrites the newest record (a power cut mid-save loses both copies)",
    ),
    Mutation(
        "cal-crc-unchecked",
        STORE,
        "if (crc.u16() != crc16_ccitt(page, body)) return false;",
        "(void)crc;",
        "CalStore.*:CalBoot.*",
        "a half-programmed page counts as a record (a boot on a mix of old and new)",
    ),
    Mutation(
        "proto-save-while-on",
        PROTO,
        "if (cfg.mode != Mode::kOff) {",
        "if (false) {",
        "Protocol.*:CalBoot.*",
        "`save` is taken while the output is energised",
    ),
    Mutation(
        "cal-boot-skips-range-check",
        PERSIST,
        "if (!(v >= d.min && v <= d.max)) return false;",
        "",
        "CalBoot.*",
        "a boot runs on a stored value outside its parameter's range",
    ),
]
