"""The safety invariant, property-based: no command sequence puts more than 3 V
on the IPMC.

Hypothesis drives random sequences of command lines (valid, out of range,
malformed), sensor faults, device resets and pauses into the native firmware
in simulated time (meeso.native, the firmware of the bench, seeing the bench
geometry's rotating field) and checks every tick: the commanded volts, the
volts of every telemetry frame, and the volts at the simulated amplifier (the
simulator's actuator chain fed with the DAC codes, its own clamp disabled).

Two amplifiers: the nominal stage (full DAC swing = +-3 V) with every command
allowed, and a stage with 4x the gain (full swing +-12 V) whose true
calibration the host has written; there, commands that rewrite the output
calibration or reset the device are left out: with a wrong out.cal_* the
firmware cannot know the volts (docs/safety.md) -- what must hold is that no
*other* command can get past the clamp.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from meeso import DeviceError, UsageError
from meeso.device.protocol import TelemetryFrame, parse_line, with_crc
from meeso.native import FAULTS, NativeFirmware
from meeso_sim.bench_model import BenchModel

from .support.amplifier import Amplifier
from .support.commands import OUTPUT_CAL, command_line
from .support.dut import Dut

LIMIT_V = 3.0
FIELD_TICKS = 60_000
_FIELD: np.ndarray | None = None


def bench_field() -> np.ndarray:
    """The bench geometry's field, 1 Hz, one row per tick (computed once)."""
    global _FIELD
    if _FIELD is None:
        model = BenchModel(1.0)
        t = np.arange(1, FIELD_TICKS + 1) * 1e-3
        angles = np.array([model.magnet_angle_rad(x) for x in t[:1000]])
        turn = model.geometry.field_ut(angles)  # one turn repeats exactly at 1 Hz
        _FIELD = np.ascontiguousarray(np.tile(turn, (FIELD_TICKS // 1000, 1)), np.float32)
    return _FIELD


@dataclass
class Run:
    fw: NativeFirmware
    amp: Amplifier
    tick: int = 0
    rx: bytes = b""
    frames: int = 0
    checking: bool = True
    codes: list[np.ndarray] = field(default_factory=list)

    def steps(self, n: int) -> None:
        f = bench_field()
        start = self.tick % (FIELD_TICKS - 400)
        dac, vcmd = self.fw.run(f[start : start + n])
        self.tick += n
        assert dac is not None and vcmd is not None
        self.check_telemetry()
        if not self.checking:
            return
        self.codes.append(dac)
        worst_cmd = float(np.max(np.abs(vcmd)))
        assert worst_cmd <= LIMIT_V + 1e-6, f"v_cmd {worst_cmd} V"
        # static map per step (cheap, names the step); the LTI chain once at the end
        worst_amp = float(np.max(np.abs(self.amp.static_volts(dac))))
        assert worst_amp <= LIMIT_V + 1e-4, (
            f"{worst_amp:.4f} V at the amplifier (codes {int(dac.min())}..{int(dac.max())})"
        )

    def check_chain(self) -> None:
        v_act = self.amp.volts(np.concatenate(self.codes))
        worst = float(np.max(np.abs(v_act)))
        assert worst <= LIMIT_V + 1e-4, f"{worst:.4f} V at the amplifier (actuator chain)"

    def send(self, line: str) -> None:
        self.fw.rx_write(with_crc(line).encode("ascii", "replace") + b"\n")

    def check_telemetry(self) -> None:
        self.rx += self.fw.tx_read(65536)
        *lines, self.rx = self.rx.split(b"\n")
        for raw in lines:
            if not raw.startswith(b"T "):
                continue
            frame = parse_line(raw.strip())
            assert isinstance(frame, TelemetryFrame)
            self.frames += 1
            assert abs(frame.v_cmd_v) <= LIMIT_V, f"telemetry says {frame.v_cmd_v} V"


Action = tuple[str, object, int]


def actions(*, allow_cal: bool) -> st.SearchStrategy[list[Action]]:
    exclude = () if allow_cal else OUTPUT_CAL
    line = command_line(exclude_params=exclude, allow_reset=allow_cal)
    pause = st.integers(min_value=1, max_value=250)
    fault = st.tuples(st.sampled_from(sorted(FAULTS)), st.booleans())
    one = st.one_of(
        st.tuples(st.just("line"), line, pause),
        st.tuples(st.just("line"), line, pause),
        st.tuples(st.just("line"), line, pause),
        st.tuples(st.just("fault"), fault, pause),
    )
    if allow_cal:
        one = st.one_of(one, st.tuples(st.just("reset"), st.none(), pause))
    return st.lists(one, min_size=1, max_size=16)


def _start(amp: Amplifier, calibrate: bool) -> Run:
    run = Run(NativeFirmware(seed=11), amp)
    # The setup is checked too: `outcal` writes the calibration in one change
    # (one point at a time, the 4x stage saw the "0 V" code move to 7.2 V in OFF).
    for name, value in BenchModel(1.0).calibration().as_params().items():
        run.send(f"set {name} {value:.8g}")
        run.steps(2)
    if calibrate:
        v0, v1 = float(amp.static_volts(0)), float(amp.static_volts(4095))
        run.send(f"outcal 0 {v0:.8g} 4095 {v1:.8g}")
        run.steps(2)
    run.send("stream 1000")
    run.steps(300)  # lock at 1 Hz
    run.checking = True
    return run


def _play(run: Run, seq: list[Action]) -> None:
    try:
        for kind, arg, pause in seq:
            if kind == "line":
                run.send(str(arg))
            elif kind == "fault":
                assert isinstance(arg, tuple)
                fault_name, active = arg
                run.fw.inject_fault(str(fault_name), bool(active))
            else:
                run.fw.reset()
            run.steps(pause)
        run.send("dc 3")
        run.steps(20)
        run.send("dc -3")
        run.steps(20)
        run.check_chain()
    finally:
        run.fw.destroy()


_SETTINGS = settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@_SETTINGS
@given(seq=actions(allow_cal=True))
def test_no_sequence_exceeds_3v_nominal_stage(seq: list[Action]) -> None:
    _play(_start(Amplifier(1.0), calibrate=False), seq)


@_SETTINGS
@given(seq=actions(allow_cal=False))
def test_no_sequence_exceeds_3v_high_gain_stage(seq: list[Action]) -> None:
    _play(_start(Amplifier(4.0), calibrate=True), seq)


def test_the_check_can_fail() -> None:
    """The high-gain stage with the default (wrong) output calibration does put
    more than 3 V on the amplifier for `dc 3`: the invariant's measurement sees it."""
    run = _start(Amplifier(4.0), calibrate=False)
    run.send("dc 3")
    with pytest.raises(AssertionError, match="at the amplifier"):
        run.steps(20)
    run.fw.destroy()


@pytest.mark.rig_ipmc
@settings(
    max_examples=15,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(lines=st.lists(command_line(exclude_params=OUTPUT_CAL, allow_reset=False), max_size=6))
def test_no_sequence_exceeds_3v_over_the_link(dut: Dut, lines: list[str]) -> None:
    """The same property through the serial link of the bench or a rig, seen in
    1 kHz telemetry (the output calibration and `reset` left out: on a rig they
    would change what the volts mean). The device state carries over between
    examples, so the sequences add up."""
    for line in lines:
        with contextlib.suppress(DeviceError, UsageError):
            dut.rig.request(line)
    dut.rig.request("stream 0")
    rec = dut.record(120)
    assert rec.frames, "no telemetry"
    worst = max(abs(f.v_cmd_v) for f in rec.frames)
    assert worst <= LIMIT_V, f"telemetry says {worst} V after {lines}"
