#include "scenarios.h"

namespace scenario {

namespace {

// The calibration for the geometry of scenarios.h, worked by hand: offset = c,
// W = M^-1 = [[1/800, -120/(800*-400)], [0, 1/-400]] = [[0.00125, 0.000375],
// [0, -0.0025]], so W (B - c) = (cos theta, sin theta) and zero_rad = 0.
// One command every other tick: the firmware takes one line per service()
// and a change needs one tick to reach the control path (E_BUSY otherwise).
#define MEESO_CAL_EVENTS                                              \
  {2, EventKind::kCommand, "set cal.offset_x_ut 150", 0.0f, 0},       \
      {4, EventKind::kCommand, "set cal.offset_y_ut -60", 0.0f, 0},   \
      {6, EventKind::kCommand, "set cal.w_xx 0.00125", 0.0f, 0},      \
      {8, EventKind::kCommand, "set cal.w_xy 0.000375", 0.0f, 0},     \
      {10, EventKind::kCommand, "set cal.w_yx 0", 0.0f, 0},           \
      {12, EventKind::kCommand, "set cal.w_yy -0.0025", 0.0f, 0},     \
      {14, EventKind::kCommand, "set cal.zero_rad 0", 0.0f, 0}

const Event kSquare1Hz[] = {
    MEESO_CAL_EVENTS,
    {40, EventKind::kCommand, "square amplitude_v=3 phase_deg=270", 0.0f, 0},
    {3000, EventKind::kCommand, "status", 0.0f, 0},
    {4500, EventKind::kCommand, "square duty=0.25", 0.0f, 0},
};

const Event kSine2Hz[] = {
    MEESO_CAL_EVENTS,
    {20, EventKind::kCommand, "set phase.latency_ms 2", 0.0f, 0},
    {40, EventKind::kCommand, "sine amplitude_v=2.5 phase_deg=90 offset_v=0.25", 0.0f, 0},
    {3000, EventKind::kCommand, "sine phase_deg=-45", 0.0f, 0},
};

const Event kDelay1Hz[] = {
    MEESO_CAL_EVENTS,
    {40, EventKind::kCommand, "delay samples=250 amplitude_v=3", 0.0f, 0},
    {2500, EventKind::kCommand, "set delay.axis x", 0.0f, 0},
    {3500, EventKind::kCommand, "set delay.invert 1", 0.0f, 0},
    {4500, EventKind::kCommand, "delay samples=1000", 0.0f, 0},
};

const Event kDcSteps[] = {
    MEESO_CAL_EVENTS,
    {30, EventKind::kCommand, "dc 2.5", 0.0f, 0},
    {500, EventKind::kCommand, "dc -7", 0.0f, 0},  // E_RANGE: nothing changes
    {900, EventKind::kCommand, "dc -1.25", 0.0f, 0},
    {1300, EventKind::kCommand, "set out.limit_v 1", 0.0f, 0},
    {1700, EventKind::kCommand, "dc 2", 0.0f, 0},  // clamped by out.limit_v
    {2100, EventKind::kCommand, "outcal 0 -3.2 4095 3", 0.0f, 0},
    {2500, EventKind::kCommand, "outcal 0 -3.2 0 3", 0.0f, 0},  // degenerate: refused
    {2900, EventKind::kCommand, "set out.limit_v 3", 0.0f, 0},
    {3300, EventKind::kCommand, "dc 3", 0.0f, 0},
    {3700, EventKind::kCommand, "off", 0.0f, 0},
};

const Event kFreqSteps[] = {
    MEESO_CAL_EVENTS,
    {40, EventKind::kCommand, "square amplitude_v=3 phase_deg=270", 0.0f, 0},
    {4000, EventKind::kFreq, 0, 2.0f, 0},
    {7000, EventKind::kFreq, 0, 0.5f, 0},
    {11900, EventKind::kCommand, "status", 0.0f, 0},
};

const Event kReverse4Hz[] = {
    MEESO_CAL_EVENTS,
    {40, EventKind::kCommand, "sine amplitude_v=3 phase_deg=0 offset_v=0", 0.0f, 0},
    {2500, EventKind::kFreq, 0, 0.25f, 0},
};

const Event kUnplug[] = {
    MEESO_CAL_EVENTS,
    {40, EventKind::kCommand, "square amplitude_v=3 phase_deg=270", 0.0f, 0},
    {3000, EventKind::kFaultOn, 0, 0.0f, 6},   // MEESO_FAULT_UNPLUG
    {3400, EventKind::kFaultOff, 0, 0.0f, 6},
    {3410, EventKind::kCommand, "status", 0.0f, 0},
    {5500, EventKind::kCommand, "clear", 0.0f, 0},
};

const Event kBusFaults[] = {
    MEESO_CAL_EVENTS,
    {40, EventKind::kCommand, "sine amplitude_v=2 phase_deg=180", 0.0f, 0},
    {2000, EventKind::kFaultOn, 0, 0.0f, 2},  // stuck bus
    {2100, EventKind::kFaultOff, 0, 0.0f, 2},
    {3000, EventKind::kFaultOn, 0, 0.0f, 1},  // NAK
    {3020, EventKind::kFaultOff, 0, 0.0f, 1},
    {4000, EventKind::kFaultOn, 0, 0.0f, 5},  // sensor reset (one shot)
    {4001, EventKind::kFaultOff, 0, 0.0f, 5},
    {5000, EventKind::kFaultOn, 0, 0.0f, 3},  // stale data
    {5200, EventKind::kFaultOff, 0, 0.0f, 3},
    {5600, EventKind::kFaultOn, 0, 0.0f, 4},  // wrong device
    {5700, EventKind::kFaultOff, 0, 0.0f, 4},
    {7400, EventKind::kCommand, "status", 0.0f, 0},
};

const Event kProtocolMix[] = {
    MEESO_CAL_EVENTS,
    {20, EventKind::kCommand, "id", 0.0f, 0},
    {22, EventKind::kCommand, "stream 100", 0.0f, 0},
    {24, EventKind::kCommand, "params", 0.0f, 0},
    {26, EventKind::kCommand, "param 3", 0.0f, 0},
    {28, EventKind::kCommand, "@q7 get sine.phase_deg", 0.0f, 0},
    {30, EventKind::kCommand, "frobnicate", 0.0f, 0},
    {32, EventKind::kCommand, "@a1 ping*0000", 0.0f, 0},  // wrong CRC: E_CRC
    {34, EventKind::kCommand,
     "set sine.phase_deg 1111111111111111111111111111111111111111111111111111111111111111111111"
     "111111111111111111111111111111111111111111111111111",
     0.0f, 0},  // > 120 bytes: E_TOOLONG
    {36, EventKind::kCommand, "set sensor.osr 0", 0.0f, 0},
    {38, EventKind::kCommand, "set sensor.dig_filt 0", 0.0f, 0},  // illegal pair: refused
    {40, EventKind::kCommand, "help", 0.0f, 0},
    {42, EventKind::kCommand, "square amplitude_v=2.75 phase_deg=90 duty=0.5", 0.0f, 0},
    {44, EventKind::kCommand, "square amplitude_v=9", 0.0f, 0},  // E_RANGE
    {46, EventKind::kCommand, "set delay.axis z", 0.0f, 0},  // not an enum name
    {48, EventKind::kCommand, "set sensor.osr 1", 0.0f, 0},
    {2500, EventKind::kCommand, "stream 1000", 0.0f, 0},
    {2600, EventKind::kCommand, "stream 0", 0.0f, 0},
    {2602, EventKind::kCommand, "status", 0.0f, 0},
};

// TABLE: a 16-point sine-like table uploaded before the law is on, then, with
// the law running, a bad put, an incomplete and a mismatched commit (refused,
// nothing changes), a 5-point table switched in atomically, and readbacks.
// CRCs: table_crc() of docs/protocol.md over these values.
const Event kTable1Hz[] = {
    MEESO_CAL_EVENTS,
    {20, EventKind::kCommand, "table begin 16", 0.0f, 0},
    {22, EventKind::kCommand, "table put 0 0 1072 1980 2587 2800 2587 1980 1072 0 -1072 -1980 -2587", 0.0f, 0},
    {24, EventKind::kCommand, "table put 12 -2800 -2587 -1980 -1072", 0.0f, 0},
    {26, EventKind::kCommand, "table commit BB0F", 0.0f, 0},
    {40, EventKind::kCommand, "table phase_deg=90", 0.0f, 0},
    {2500, EventKind::kCommand, "table begin 5", 0.0f, 0},
    {2502, EventKind::kCommand, "table put 0 3000 -3000 3200 0 -750", 0.0f, 0},  // E_RANGE
    {2504, EventKind::kCommand, "table put 0 3000 -3000 1500", 0.0f, 0},
    {2506, EventKind::kCommand, "table commit 8BA9", 0.0f, 0},  // incomplete: E_TABLE
    {2508, EventKind::kCommand, "table put 3 0 -750", 0.0f, 0},
    {2510, EventKind::kCommand, "table commit 1234", 0.0f, 0},  // wrong CRC: E_TABLE
    {2512, EventKind::kCommand, "status", 0.0f, 0},
    {3500, EventKind::kCommand, "table commit 8BA9", 0.0f, 0},
    {3502, EventKind::kCommand, "table get", 0.0f, 0},
    {3504, EventKind::kCommand, "id", 0.0f, 0},
    {4500, EventKind::kCommand, "table phase_deg=-45", 0.0f, 0},
};

#undef MEESO_CAL_EVENTS

#define MEESO_N(a) static_cast<uint32_t>(sizeof(a) / sizeof(a[0]))

// Minimum distinct codes: SQUARE/DELAY/protocol_mix's SQUARE give 0 V and the
// amplitude's code (2); DC steps 2.5, -1.25, the 1 V limit, 3 V and 0 V (5);
// a SINE at 2-3 V amplitude sweeps well over 1000 of the 4096 codes.

const Scenario kScenarios[] = {
    {"square_1hz", 6000, 11, 1.0f, 8.0f, kSquare1Hz, MEESO_N(kSquare1Hz), 2},
    {"sine_2hz_latency", 5000, 12, 2.0f, 8.0f, kSine2Hz, MEESO_N(kSine2Hz), 1000},
    {"delay_1hz", 6000, 13, 1.0f, 8.0f, kDelay1Hz, MEESO_N(kDelay1Hz), 2},
    {"dc_steps", 4000, 14, 0.5f, 8.0f, kDcSteps, MEESO_N(kDcSteps), 5},
    {"freq_steps", 12000, 15, 1.0f, 8.0f, kFreqSteps, MEESO_N(kFreqSteps), 2},
    {"reverse_4hz", 5000, 16, -4.0f, 8.0f, kReverse4Hz, MEESO_N(kReverse4Hz), 1000},
    {"unplug", 6000, 17, 1.0f, 8.0f, kUnplug, MEESO_N(kUnplug), 2},
    {"bus_faults", 7500, 18, 1.5f, 8.0f, kBusFaults, MEESO_N(kBusFaults), 1000},
    {"protocol_mix", 3000, 19, 2.0f, 8.0f, kProtocolMix, MEESO_N(kProtocolMix), 2},
    {"table_1hz", 6000, 20, 1.0f, 8.0f, kTable1Hz, MEESO_N(kTable1Hz), 1000},
};

}  // namespace

uint32_t count() { return MEESO_N(kScenarios); }

const Scenario& get(uint32_t i) { return kScenarios[i]; }

}  // namespace scenario
