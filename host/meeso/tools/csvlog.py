"""CSV telemetry log: a `#` metadata header, one row per frame, a `# summary` line.

Rows are written whole (one write per row) and flushed every `flush_every`
rows, so a log cut short by Ctrl-C still holds a header and whole rows; the
stream command closes it in a `finally`, which adds the summary.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from ..device.protocol import TELEMETRY_FIELDS, TelemetryFrame
from ..device.rig import Identity, ParamInfo

# The device's telemetry fields, host time in front, and the DAC code turned
# into volts (v_out_v) right after it.
_AFTER_CODE = TELEMETRY_FIELDS.index("dac_code") + 1
COLUMNS = (
    "host_t_s",
    *TELEMETRY_FIELDS[:_AFTER_CODE],
    "v_out_v",
    *TELEMETRY_FIELDS[_AFTER_CODE:],
)


@dataclass(frozen=True)
class OutputCalibration:
    """Two-point DAC code -> volts map, as the device's out.cal_* parameters say."""

    code_a: int = 0
    volts_a: float = -3.0
    code_b: int = 4095
    volts_b: float = 3.0

    @classmethod
    def from_params(cls, params: list[ParamInfo]) -> OutputCalibration:
        by_name = {p.name: p.value for p in params}
        try:
            return cls(
                code_a=int(by_name["out.cal_code_a"]),
                volts_a=float(by_name["out.cal_volts_a"]),
                code_b=int(by_name["out.cal_code_b"]),
                volts_b=float(by_name["out.cal_volts_b"]),
            )
        except (KeyError, ValueError):
            return cls()

    def volts(self, code: int) -> float:
        if self.code_b == self.code_a:
            return float("nan")
        slope = (self.volts_b - self.volts_a) / (self.code_b - self.code_a)
        return self.volts_a + (code - self.code_a) * slope


class CsvLog:
    def __init__(
        self,
        path: Path,
        *,
        identity: Identity | None,
        params: list[ParamInfo],
        rate_hz: float,
        port: str,
        flush_every: int = 250,
        requested_rate_hz: float | None = None,
    ) -> None:
        self.path = path
        self.requested_rate_hz = requested_rate_hz
        self.flush_every = flush_every
        self.cal = OutputCalibration.from_params(params)
        self.frames = 0
        self.gaps = 0
        self.dropped = 0
        self._last_seq: int | None = None
        self._t0: float | None = None
        self._closed = False
        self._f: TextIO = path.open("w", encoding="ascii", newline="\n")
        self._write_header(identity, params, rate_hz, port)

    def _write_header(
        self, identity: Identity | None, params: list[ParamInfo], rate_hz: float, port: str
    ) -> None:
        now = dt.datetime.now(dt.UTC).isoformat(timespec="milliseconds")
        lines = ["# meeso telemetry log"]
        if identity is not None:
            lines += [
                f"# fw={identity.fw}",
                f"# build={identity.build}",
                f"# proto={identity.proto}",
                f"# boot={identity.boot}",
                f"# board={identity.board}",
            ]
        lines += [f"# host_start={now}", f"# rate_hz={rate_hz:g}"]
        if self.requested_rate_hz is not None:
            lines.append(f"# requested_rate_hz={self.requested_rate_hz:g}")
        lines.append(f"# port={port}")
        lines += [f"# param {p.name}={p.value}" for p in params]
        lines.append(",".join(COLUMNS))
        self._f.write("\n".join(lines) + "\n")
        self._f.flush()

    def write(self, frame: TelemetryFrame, host_t_s: float) -> None:
        if self._last_seq is not None and frame.seq > self._last_seq + 1:
            self.gaps += frame.seq - self._last_seq - 1
        self._last_seq = frame.seq
        v_out = self.cal.volts(frame.dac_code)
        self._f.write(
            f"{host_t_s:.6f},{frame.seq},{frame.tick},{frame.bx_ut:.1f},{frame.by_ut:.1f},"
            f"{frame.theta_rad:.4f},{frame.freq_hz:.3f},{frame.lock},{frame.v_cmd_v:.4f},"
            f"{frame.dac_code},{v_out:.4f},{frame.faults:x},{frame.tick_us}\n"
        )
        self.frames += 1
        if self.frames % self.flush_every == 0:
            self._f.flush()

    def note(self, text: str) -> None:
        """A `#` comment between rows (e.g. a device reset), kept in time order."""
        self._f.write(f"# {text}\n")
        self._f.flush()

    def close(self, dropped: int = 0, ended: str = "") -> None:
        """ended: why the recording stopped (duration, interrupted, disconnected, error)."""
        if self._closed:
            return
        self._closed = True
        self.dropped = dropped
        why = f" ended={ended}" if ended else ""
        self._f.write(f"# summary frames={self.frames} gaps={self.gaps} dropped={dropped}{why}\n")
        self._f.close()

    def __enter__(self) -> CsvLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close(self.dropped)


def read_log(path: Path) -> tuple[dict[str, str], dict[str, list[float]]]:
    """(metadata, columns) of a log written by CsvLog."""
    meta: dict[str, str] = {}
    cols: dict[str, list[float]] = {}
    names: list[str] = []
    with path.open(encoding="ascii") as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("#"):
                body = line[1:].strip()
                key, sep, value = body.partition("=")
                if sep:
                    meta[key.strip()] = value
                continue
            if not names:
                names = line.split(",")
                cols = {n: [] for n in names}
                continue
            parts = line.split(",")
            if len(parts) != len(names):
                continue
            for n, v in zip(names, parts, strict=True):
                cols[n].append(float(int(v, 16)) if n == "faults" else float(v))
    return meta, cols
