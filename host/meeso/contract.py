"""The meeso contract for Python: GENERATED from firmware/contract/contract.toml by firmware/contract/generate.py: do not edit; run `make generate`.

Modes, lock states, fault bits, error codes, telemetry fields, the parameter table and
the native library's state struct, as the firmware has them. This module imports
nothing of meeso: every other module may read it.
"""

# ruff: noqa: E501

from __future__ import annotations

from dataclasses import dataclass

PROTO_VERSION = 1
TICK_US = 1000
HARD_LIMIT_V = 3.0
DELAY_MAX_SAMPLES = 2000
TABLE_MAX_POINTS = 64
TABLE_LIMIT_MV = 3000
# The output read-back divider and ADC ([loopback]; docs/firmware.md, output self-test).
LOOPBACK_R_IN_OHM = 100000.0
LOOPBACK_R_UP_OHM = 24000.0
LOOPBACK_R_DOWN_OHM = 30000.0
LOOPBACK_ADC_REF_V = 3.3
LOOPBACK_ADC_COUNTS = 4096
LOOPBACK_BLOCK_TICKS = 64

# Mode names; the index is the number telemetry and the native state carry.
MODES: tuple[str, ...] = (
    "off",
    "dc",
    "sine",
    "square",
    "delay",
    "table",
)
# The keys each mode command reports in its reply (under the prefix `<mode>.`).
MODE_REPLY_KEYS: dict[str, tuple[str, ...]] = {
    "off": (),
    "dc": ("voltage_v",),
    "sine": ("amplitude_v", "phase_deg", "offset_v"),
    "square": ("amplitude_v", "phase_deg", "duty"),
    "delay": ("samples", "amplitude_v"),
    "table": ("phase_deg",),
}
LOCK_NAMES: tuple[str, ...] = (
    "none",
    "acquiring",
    "locked",
)
FAULT_NAMES: dict[int, str] = {
    0x01: "sensor_nak",
    0x02: "sensor_timeout",
    0x04: "sensor_stale",
    0x08: "sensor_wrong_id",
    0x10: "sensor_error",
    0x20: "host_timeout",
    0x40: "tick_overrun",
}
SENSOR_FAULT_MASK = 0x1F
ERROR_NAMES: dict[int, str] = {
    1: "E_UNKNOWN",
    2: "E_ARG",
    3: "E_RANGE",
    4: "E_BUSY",
    5: "E_FAULT",
    6: "E_CRC",
    7: "E_TOOLONG",
    8: "E_READONLY",
    9: "E_TABLE",
    10: "E_SAVE",
}
ERROR_HINTS: dict[str, str] = {
    "E_UNKNOWN": "see `meeso params` for the parameter names or `meeso --help` for commands",
    "E_ARG": "check the argument format (numbers like 2.5, enum names, 0/1 for booleans)",
    "E_RANGE": "use a value inside the allowed range",
    "E_BUSY": "the device was still applying the previous change; retry",
    "E_FAULT": "a fault is active; `meeso status` shows it; fix the cause, then `meeso clear`",
    "E_CRC": "the line was corrupted on the way; retry",
    "E_TOOLONG": "the line exceeded 120 bytes",
    "E_READONLY": "this parameter cannot be set",
    "E_TABLE": "upload the whole table again: table begin, every point with table put, then table commit <crc>",
    "E_SAVE": "send `off` first (a save is taken only while the output is OFF); if it still fails, the board's flash is at fault",
}
E_UNKNOWN = 1
E_ARG = 2
E_RANGE = 3
E_BUSY = 4
E_FAULT = 5
E_CRC = 6
E_TOOLONG = 7
E_READONLY = 8
E_TABLE = 9
E_SAVE = 10

# Telemetry: `T <field> ...` in this order; kind u32 (decimal), fixed (float), hex.
TELEMETRY_FIELDS: tuple[str, ...] = (
    "seq",
    "tick",
    "bx_ut",
    "by_ut",
    "theta_rad",
    "freq_hz",
    "lock",
    "v_cmd_v",
    "dac_code",
    "faults",
    "tick_us",
)
TELEMETRY_KINDS: dict[str, str] = {
    "seq": "u32",
    "tick": "u32",
    "bx_ut": "fixed",
    "by_ut": "fixed",
    "theta_rad": "fixed",
    "freq_hz": "fixed",
    "lock": "u32",
    "v_cmd_v": "fixed",
    "dac_code": "u32",
    "faults": "hex",
    "tick_us": "u32",
}


@dataclass(frozen=True)
class ParamSpec:
    """One row of the parameter table, as `param <i>` enumerates it."""

    index: int
    name: str
    type: str  # f float, i int, b bool, e enum
    unit: str
    min: float  # enums: 0 (the first value's index)
    max: float  # enums: the last value's index
    default: str  # as the device shows it (enums: the value name)
    readonly: bool  # `set` refuses it (E_READONLY)
    values: tuple[str, ...]  # enum value names, () otherwise
    meaning: str


PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec(
        index=0,
        name="mode",
        type="e",
        unit="-",
        min=0.0,
        max=5.0,
        default="off",
        readonly=False,
        values=("off", "dc", "sine", "square", "delay", "table"),
        meaning="active voltage law",
    ),
    ParamSpec(
        index=1,
        name="dc.voltage_v",
        type="f",
        unit="V",
        min=-3.0,
        max=3.0,
        default="0",
        readonly=False,
        values=(),
        meaning="DC law: constant volts",
    ),
    ParamSpec(
        index=2,
        name="sine.amplitude_v",
        type="f",
        unit="V",
        min=0.0,
        max=3.0,
        default="3",
        readonly=False,
        values=(),
        meaning="Eq. 10 amplitude",
    ),
    ParamSpec(
        index=3,
        name="sine.phase_deg",
        type="f",
        unit="deg",
        min=-360.0,
        max=360.0,
        default="0",
        readonly=False,
        values=(),
        meaning="Eq. 10 phase phi",
    ),
    ParamSpec(
        index=4,
        name="sine.offset_v",
        type="f",
        unit="V",
        min=-3.0,
        max=3.0,
        default="0",
        readonly=False,
        values=(),
        meaning="added to the sine",
    ),
    ParamSpec(
        index=5,
        name="square.amplitude_v",
        type="f",
        unit="V",
        min=0.0,
        max=3.0,
        default="3",
        readonly=False,
        values=(),
        meaning="Eq. 11 high level",
    ),
    ParamSpec(
        index=6,
        name="square.phase_deg",
        type="f",
        unit="deg",
        min=-360.0,
        max=360.0,
        default="270",
        readonly=False,
        values=(),
        meaning="Eq. 11 phase phi (the paper's choice: 3 pi / 2)",
    ),
    ParamSpec(
        index=7,
        name="square.duty",
        type="f",
        unit="-",
        min=0.0,
        max=1.0,
        default="0.5",
        readonly=False,
        values=(),
        meaning="fraction of a turn at the high level",
    ),
    ParamSpec(
        index=8,
        name="delay.samples",
        type="i",
        unit="tick",
        min=1.0,
        max=2000.0,
        default="250",
        readonly=False,
        values=(),
        meaning="Eq. 13's k in 1 ms ticks (the paper's 250: a quarter turn at 1 Hz)",
    ),
    ParamSpec(
        index=9,
        name="delay.amplitude_v",
        type="f",
        unit="V",
        min=0.0,
        max=3.0,
        default="3",
        readonly=False,
        values=(),
        meaning="Eq. 13's high level (the paper's 3 V)",
    ),
    ParamSpec(
        index=10,
        name="delay.axis",
        type="e",
        unit="-",
        min=0.0,
        max=1.0,
        default="y",
        readonly=False,
        values=("x", "y"),
        meaning="sensor axis thresholded",
    ),
    ParamSpec(
        index=11,
        name="delay.invert",
        type="b",
        unit="-",
        min=0.0,
        max=1.0,
        default="0",
        readonly=False,
        values=(),
        meaning="high when the axis is below its midpoint",
    ),
    ParamSpec(
        index=12,
        name="phase.latency_ms",
        type="f",
        unit="ms",
        min=0.0,
        max=50.0,
        default="0",
        readonly=False,
        values=(),
        meaning="predict theta this far ahead of the DAC edge (sensor->IPMC delay)",
    ),
    ParamSpec(
        index=13,
        name="cal.offset_x_ut",
        type="f",
        unit="uT",
        min=-100000.0,
        max=100000.0,
        default="0",
        readonly=False,
        values=(),
        meaning="field ellipse centre, X",
    ),
    ParamSpec(
        index=14,
        name="cal.offset_y_ut",
        type="f",
        unit="uT",
        min=-100000.0,
        max=100000.0,
        default="0",
        readonly=False,
        values=(),
        meaning="field ellipse centre, Y",
    ),
    ParamSpec(
        index=15,
        name="cal.w_xx",
        type="f",
        unit="1/uT",
        min=-1.0,
        max=1.0,
        default="0.001",
        readonly=False,
        values=(),
        meaning="whitening matrix W, row x col x (identity/1000: ~1 mT -> unit circle)",
    ),
    ParamSpec(
        index=16,
        name="cal.w_xy",
        type="f",
        unit="1/uT",
        min=-1.0,
        max=1.0,
        default="0",
        readonly=False,
        values=(),
        meaning="whitening matrix W, row x col y",
    ),
    ParamSpec(
        index=17,
        name="cal.w_yx",
        type="f",
        unit="1/uT",
        min=-1.0,
        max=1.0,
        default="0",
        readonly=False,
        values=(),
        meaning="whitening matrix W, row y col x",
    ),
    ParamSpec(
        index=18,
        name="cal.w_yy",
        type="f",
        unit="1/uT",
        min=-1.0,
        max=1.0,
        default="0.001",
        readonly=False,
        values=(),
        meaning="whitening matrix W, row y col y",
    ),
    ParamSpec(
        index=19,
        name="cal.zero_rad",
        type="f",
        unit="rad",
        min=-6.2832,
        max=6.2832,
        default="0",
        readonly=False,
        values=(),
        meaning="magnet angle at which the whitened field points along +x",
    ),
    ParamSpec(
        index=20,
        name="out.cal_code_a",
        type="i",
        unit="code",
        min=0.0,
        max=4095.0,
        default="0",
        readonly=True,
        values=(),
        meaning="output calibration point A: DAC code (written by outcal)",
    ),
    ParamSpec(
        index=21,
        name="out.cal_volts_a",
        type="f",
        unit="V",
        min=-20.0,
        max=20.0,
        default="-3",
        readonly=True,
        values=(),
        meaning="volts measured at the IPMC for point A (written by outcal)",
    ),
    ParamSpec(
        index=22,
        name="out.cal_code_b",
        type="i",
        unit="code",
        min=0.0,
        max=4095.0,
        default="4095",
        readonly=True,
        values=(),
        meaning="output calibration point B: DAC code (written by outcal)",
    ),
    ParamSpec(
        index=23,
        name="out.cal_volts_b",
        type="f",
        unit="V",
        min=-20.0,
        max=20.0,
        default="3",
        readonly=True,
        values=(),
        meaning="volts measured at the IPMC for point B (written by outcal)",
    ),
    ParamSpec(
        index=24,
        name="out.limit_v",
        type="f",
        unit="V",
        min=0.0,
        max=3.0,
        default="3",
        readonly=False,
        values=(),
        meaning="soft output limit under the hard 3 V clamp",
    ),
    ParamSpec(
        index=25,
        name="sensor.address",
        type="i",
        unit="-",
        min=12.0,
        max=31.0,
        default="12",
        readonly=False,
        values=(),
        meaning="7-bit I2C address (0x0C; 0x18 on newer Adafruit boards)",
    ),
    ParamSpec(
        index=26,
        name="sensor.osr",
        type="i",
        unit="-",
        min=0.0,
        max=3.0,
        default="0",
        readonly=False,
        values=(),
        meaning="MLX90393 magnetic oversampling OSR",
    ),
    ParamSpec(
        index=27,
        name="sensor.dig_filt",
        type="i",
        unit="-",
        min=0.0,
        max=7.0,
        default="2",
        readonly=False,
        values=(),
        meaning="MLX90393 DIG_FILT; (osr,dig_filt) (0,0) (0,1) (1,0) are illegal",
    ),
    ParamSpec(
        index=28,
        name="sensor.range_ut",
        type="f",
        unit="uT",
        min=100.0,
        max=50000.0,
        default="5000",
        readonly=False,
        values=(),
        meaning="largest |B| per axis expected; picks gain/resolution so it cannot clip",
    ),
    ParamSpec(
        index=29,
        name="sup.stale_limit_ms",
        type="i",
        unit="ms",
        min=2.0,
        max=1000.0,
        default="20",
        readonly=False,
        values=(),
        meaning="no fresh sample for longer -> sensor_stale fault",
    ),
    ParamSpec(
        index=30,
        name="sup.host_timeout_ms",
        type="i",
        unit="ms",
        min=0.0,
        max=60000.0,
        default="0",
        readonly=False,
        values=(),
        meaning="0 = off; else mode OFF when the host is silent this long",
    ),
    ParamSpec(
        index=31,
        name="tele.rate_hz",
        type="i",
        unit="Hz",
        min=0.0,
        max=1000.0,
        default="0",
        readonly=False,
        values=(),
        meaning="telemetry rate, 0 = off (1000 / a whole number of ticks)",
    ),
    ParamSpec(
        index=32,
        name="table.phase_deg",
        type="f",
        unit="deg",
        min=-360.0,
        max=360.0,
        default="0",
        readonly=False,
        values=(),
        meaning="TABLE law phase phi: V = table(theta + phi) (upload: table begin)",
    ),
    ParamSpec(
        index=33,
        name="term.echo",
        type="b",
        unit="-",
        min=0.0,
        max=1.0,
        default="0",
        readonly=True,
        values=(),
        meaning="echo typed bytes (Backspace erases); set by `echo on|off` only",
    ),
)
PARAM_BY_NAME: dict[str, ParamSpec] = {p.name: p for p in PARAMS}

# The native library (firmware/native/meeso_native.h).
NATIVE_ABI_VERSION = 2
# meeso_native_state, in layout order: (member, C type).
NATIVE_STATE_FIELDS: tuple[tuple[str, str], ...] = (
    ("tick", "uint32_t"),
    ("t_us", "uint64_t"),
    ("theta_rad", "float"),
    ("freq_hz", "float"),
    ("lock", "int32_t"),
    ("mode", "int32_t"),
    ("faults_active", "uint32_t"),
    ("faults_latched", "uint32_t"),
    ("overruns", "uint32_t"),
    ("tele_drops", "uint32_t"),
    ("rx_drops", "uint32_t"),
    ("sensor_samples", "uint32_t"),
    ("v_cmd_v", "float"),
    ("dac_code", "uint16_t"),
    ("bx_ut", "float"),
    ("by_ut", "float"),
    ("amp_enabled", "int32_t"),
)
# meeso_native_inject_fault codes.
NATIVE_FAULTS: dict[str, int] = {
    "nak": 1,
    "stuck_bus": 2,
    "stale": 3,
    "wrong_id": 4,
    "sensor_reset": 5,
    "unplug": 6,
    "loop_open": 7,
    "amp_gain": 8,
    "amp_offset": 9,
}


@dataclass(frozen=True)
class NativeStateRecord:
    """meeso_native_state as Python values (the members of NATIVE_STATE_FIELDS)."""

    tick: int  # ticks since boot
    t_us: int  # simulated time
    theta_rad: float  # tracker's magnet angle at the next DAC edge
    freq_hz: float  # tracker's frequency estimate (signed)
    lock: int  # lock state (0 none, 1 acquiring, 2 locked)
    mode: int  # mode (0 off, 1 dc, 2 sine, 3 square, 4 delay)
    faults_active: int  # active fault bits
    faults_latched: int  # sticky until the `clear` command
    overruns: int  # tick overruns
    tele_drops: int  # telemetry frames dropped because the link was full
    rx_drops: int  # host bytes lost because the RX buffer was full
    sensor_samples: int  # fresh samples delivered by the driver
    v_cmd_v: float  # commanded volts for the next edge
    dac_code: int  # code on DAC0 since the last edge
    bx_ut: float  # latest sensor reading, X
    by_ut: float  # latest sensor reading, Y
    amp_enabled: int  # the amplifier-enable line as the board last drove it: 1 on, 0 off
