"""The device under test: a meeso Rig plus, on the virtual bench, its control API.

On the bench every test gets a fresh VirtualBench (a native firmware in real
time behind a pty) with the field source it asks for, and talks to it through
`meeso.connect(bench.port)` exactly as to a board. On a rig every test shares
the session's connection; the rig is put back to the state found at session
start after each test.

Timing convention (docs/protocol.md): the firmware's tick number n runs at
simulated time (n + 1) ms and computes the code written at the DAC edge
(n + 2) ms; telemetry frame n reports that code and theta predicted for that
edge. `edge_time_s(n)` turns a frame's tick into that edge's time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import pytest
from meeso import Rig, TelemetryFrame
from meeso.vbench import VirtualBench
from meeso_sim.bench_model import BenchModel

from .manual import manual_reason

TICK_S = 0.001
EDGE_TICKS = 2  # frame tick n -> DAC edge at (n + 2) ms

FIXTURES = ("magnet", "loopback", "ipmc")


@dataclass
class Recording:
    """Frames of one telemetry stream plus what the host saw of their loss."""

    frames: list[TelemetryFrame]
    seq_gaps: int  # frames missing in seq (the device counted them as drops)
    host_drops: int  # frames lost in the host's own queue
    seq_restarts: int
    rate_hz: float

    def ticks(self) -> list[int]:
        return [f.tick for f in self.frames]

    def span_ticks(self) -> int:
        return self.frames[-1].tick - self.frames[0].tick if self.frames else 0


@dataclass
class RigSession:
    """The one connection to a real rig, and the parameters found at its start."""

    rig: Rig
    found: dict[str, str]


@dataclass
class Dut:
    rig: Rig
    bench: VirtualBench | None
    model: BenchModel | None
    fixtures: frozenset[str]
    session: RigSession | None = None

    def replace_rig(self, rig: Rig) -> None:
        """After a reconnect: this connection is the one to use (and to restore)."""
        self.rig = rig
        if self.session is not None:
            self.session.rig = rig

    @property
    def is_bench(self) -> bool:
        return self.bench is not None

    @property
    def reference_slack_ticks(self) -> int:
        """How far the reference angle may be off, in ticks: 0 for the bench's true
        angle; on a rig the sensor-stream angle lags the magnet by the age of the
        latest sample (conversion time plus up to one sample period, ~2 ms)."""
        return 0 if self.model is not None else 2

    def require_bench(self, step: str) -> VirtualBench:
        if self.bench is None:
            pytest.skip(manual_reason(step))
        return self.bench

    # ------------------------------------------------------------- time ---
    def tick_offset(self) -> int:
        """Simulated ms minus the firmware's tick count (non-zero after a device reset)."""
        bench = self.require_bench("true-angle")
        st = bench.state()
        return round(st.t_us / 1000.0) - st.tick

    def edge_time_s(self, tick: int, offset: int = 0) -> float:
        return (tick + EDGE_TICKS + offset) * TICK_S

    def true_angle_rad(self, t_s: float) -> float:
        if self.model is None:
            pytest.skip(manual_reason("true-angle"))
        return self.model.magnet_angle_rad(t_s)

    def device_tick(self) -> int:
        return self.rig.status().tick

    # -------------------------------------------------------- calibrate ---
    def apply_geometry_calibration(self) -> None:
        """On the bench: write the cal.* the bench geometry implies, so theta is
        the magnet angle. On a rig: the rig's own calibration stands (run
        `meeso calibrate sensor --zero-now` before the suite, docs/testing.md)."""
        if self.model is None:
            return
        for name, value in self.model.calibration().as_params().items():
            self.rig.set(name, value)

    # -------------------------------------------------------- telemetry ---
    def record(
        self,
        n_ticks: int,
        rate_hz: float = 1000.0,
        *,
        skip_ticks: int = 0,
        until: Callable[[list[TelemetryFrame]], bool] | None = None,
    ) -> Recording:
        """Stream until the frames span n_ticks device ticks (after skipping
        skip_ticks of settling), or earlier once `until(frames)` says so. The
        wall-clock guard only stops a dead stream; the caller asserts on what
        arrived."""
        guard_s = 5.0 + 3.0 * (n_ticks + skip_ticks) * TICK_S
        frames: list[TelemetryFrame] = []
        first_tick: int | None = None
        with self.rig.stream(rate_hz, duration_s=guard_s) as stream:
            for frame in stream:
                if first_tick is None:
                    first_tick = frame.tick
                if frame.tick - first_tick < skip_ticks:
                    continue
                frames.append(frame)
                if frame.tick - frames[0].tick >= n_ticks:
                    break
                if until is not None and until(frames):
                    break
            rec = Recording(
                frames, stream.gaps, stream.host_drops, stream.seq_restarts, stream.rate_hz
            )
        return rec

    def wait_ticks(self, n: int) -> int:
        """Let n device ticks pass (polled with `ping`); returns the tick reached."""
        start = self.rig.ping()
        tick = start
        deadline = time.monotonic() + 5.0 + 3.0 * n * TICK_S
        while tick - start < n and time.monotonic() < deadline:
            time.sleep(min(0.05, max(0.001, (n - (tick - start)) * TICK_S)))
            tick = self.rig.ping()
        return tick


def wrap_pi(x: float) -> float:
    return math.remainder(x, 2.0 * math.pi)


def rms(values: Sequence[float]) -> float:
    return math.sqrt(sum(v * v for v in values) / len(values)) if values else math.nan
