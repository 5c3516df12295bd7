"""Hypothesis strategies for command lines: valid, out of range and malformed.

Names and ranges are the parameter table of docs/protocol.md (written out
here, not read from the firmware or the contract: a deliberate oracle, so a
contract or firmware that widened a range would be caught by the invariant
rather than followed by it). The mode names are inputs and come from the contract.
"""

from __future__ import annotations

from hypothesis import strategies as st
from meeso import contract

PARAMS: dict[str, tuple[float, float]] = {
    "dc.voltage_v": (-3, 3),
    "sine.amplitude_v": (0, 3),
    "sine.phase_deg": (-360, 360),
    "sine.offset_v": (-3, 3),
    "square.amplitude_v": (0, 3),
    "square.phase_deg": (-360, 360),
    "square.duty": (0, 1),
    "delay.samples": (1, 2000),
    "delay.amplitude_v": (0, 3),
    "phase.latency_ms": (0, 50),
    "cal.offset_x_ut": (-100000, 100000),
    "cal.offset_y_ut": (-100000, 100000),
    "cal.w_xx": (-1, 1),
    "cal.w_xy": (-1, 1),
    "cal.w_yx": (-1, 1),
    "cal.w_yy": (-1, 1),
    "cal.zero_rad": (-6.2832, 6.2832),
    "out.cal_code_a": (0, 4095),
    "out.cal_volts_a": (-20, 20),
    "out.cal_code_b": (0, 4095),
    "out.cal_volts_b": (-20, 20),
    "out.limit_v": (0, 3),
    "sensor.address": (12, 31),
    "sensor.osr": (0, 3),
    "sensor.dig_filt": (0, 7),
    "sensor.range_ut": (100, 50000),
    "sup.stale_limit_ms": (2, 1000),
    "sup.host_timeout_ms": (0, 60000),
    "tele.rate_hz": (0, 1000),
}
OUTPUT_CAL = ("out.cal_code_a", "out.cal_volts_a", "out.cal_code_b", "out.cal_volts_b")
MODES = contract.MODES  # inputs, not an oracle: every mode the firmware has


def number(lo: float, hi: float) -> st.SearchStrategy[str]:
    span = hi - lo
    inside = st.floats(min_value=lo, max_value=hi, allow_nan=False)
    edge = st.sampled_from([lo, hi, lo - 1e-3 * span, hi + 1e-3 * span, 0.0])
    wild = st.floats(min_value=-1e9, max_value=1e9, allow_nan=False)
    as_text = st.one_of(inside, inside, edge, wild).map(lambda v: f"{v:.6g}")
    junk = st.sampled_from(["nan", "inf", "-inf", "1e99", "", "x", "3V", "0x10", "--1"])
    return st.one_of(as_text, as_text, as_text, junk)


def set_line(exclude: tuple[str, ...] = ()) -> st.SearchStrategy[str]:
    names = sorted(n for n in PARAMS if n not in exclude)
    plain = st.sampled_from(names).flatmap(
        lambda n: number(*PARAMS[n]).map(lambda v: f"set {n} {v}".rstrip())
    )
    enums = st.one_of(
        st.sampled_from(MODES).map(lambda m: f"set mode {m}"),
        st.sampled_from(["x", "y", "z", "0"]).map(lambda a: f"set delay.axis {a}"),
        st.sampled_from(["0", "1", "2"]).map(lambda b: f"set delay.invert {b}"),
    )
    return st.one_of(plain, plain, enums)


def _kv(key: str, lo: float, hi: float) -> st.SearchStrategy[str]:
    return number(lo, hi).map(lambda v: f"{key}={v}")


def mode_line() -> st.SearchStrategy[str]:
    sine = st.lists(
        st.one_of(_kv("amplitude_v", 0, 3), _kv("phase_deg", -360, 360), _kv("offset_v", -3, 3)),
        max_size=3,
    ).map(lambda kv: " ".join(["sine", *kv]))
    square = st.lists(
        st.one_of(_kv("amplitude_v", 0, 3), _kv("phase_deg", -360, 360), _kv("duty", 0, 1)),
        max_size=3,
    ).map(lambda kv: " ".join(["square", *kv]))
    delay = st.lists(st.one_of(_kv("samples", 1, 2000), _kv("amplitude_v", 0, 3)), max_size=2).map(
        lambda kv: " ".join(["delay", *kv])
    )
    dc = number(-3, 3).map(lambda v: f"dc {v}".rstrip())
    return st.one_of(sine, square, delay, dc, st.just("off"))


def other_line(allow_reset: bool) -> st.SearchStrategy[str]:
    fixed = ["status", "clear", "ping", "params", "param 3", "get mode", "id", "help"]
    if allow_reset:
        fixed.append("reset")
    garbage = st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=40)
    return st.one_of(
        st.sampled_from(fixed),
        number(0, 1000).map(lambda r: f"stream {r}"),
        garbage,
    )


def outcal_line() -> st.SearchStrategy[str]:
    """`outcal`, the one command that writes out.cal_* (`set` refuses them)."""
    return st.tuples(*(number(*PARAMS[n]) for n in OUTPUT_CAL)).map(
        lambda v: " ".join(["outcal", *v]).rstrip()
    )


def command_line(
    *, exclude_params: tuple[str, ...] = (), allow_reset: bool = True
) -> st.SearchStrategy[str]:
    lines = [mode_line(), mode_line(), set_line(exclude_params), other_line(allow_reset)]
    if not set(OUTPUT_CAL) & set(exclude_params):
        lines.append(outcal_line())
    return st.one_of(*lines)
