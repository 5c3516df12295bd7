"""Where researchers look at data while the rig runs: a terminal view (`meeso monitor`,
fine over SSH), PlotJuggler over UDP, and a MATLAB file of a recording.

PlotJuggler's "UDP server" data source with the JSON protocol takes one JSON object
per datagram; its "use field as timestamp" option points at `t_s`. Nothing here
binds a socket: the UDP sink only sends.
"""

from __future__ import annotations

import json
import math
import socket
from pathlib import Path
from typing import Any

from ..device.protocol import TelemetryFrame, fault_names
from ..errors import UsageError

PLOTJUGGLER_PORT = 9870  # PlotJuggler's UDP server default
LOCK_NAMES = ("none", "acquiring", "locked")


def parse_udp_target(text: str) -> tuple[str, int]:
    """`HOST:PORT`, `HOST` (port 9870) or `:PORT` (host 127.0.0.1)."""
    host, sep, port = text.rpartition(":") if ":" in text else (text, "", "")
    host = host or "127.0.0.1"
    try:
        port_n = int(port) if sep else PLOTJUGGLER_PORT
    except ValueError:
        raise UsageError(
            f"--plotjuggler {text!r}: expected HOST:PORT, e.g. 127.0.0.1:9870"
        ) from None
    if not 0 < port_n < 65536:
        raise UsageError(f"--plotjuggler {text!r}: port out of range")
    return host, port_n


def frame_record(frame: TelemetryFrame, host_t_s: float, v_out_v: float | None) -> dict[str, Any]:
    """One frame as a flat JSON object (PlotJuggler plots every numeric field)."""
    rec: dict[str, Any] = {"t_s": round(host_t_s, 6)}
    for name in ("seq", "tick", "bx_ut", "by_ut", "theta_rad", "freq_hz", "lock", "v_cmd_v"):
        rec[name] = getattr(frame, name)
    rec["dac_code"] = frame.dac_code
    if v_out_v is not None:
        rec["v_out_v"] = v_out_v
    rec["faults"] = frame.faults
    rec["tick_us"] = frame.tick_us
    return rec


class UdpJsonSink:
    """Sends each frame as one JSON datagram (PlotJuggler's JSON streaming format)."""

    def __init__(self, target: str) -> None:
        self.addr = parse_udp_target(target)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sent = 0
        self.errors = 0

    def send(self, record: dict[str, Any]) -> None:
        try:
            self._sock.sendto(json.dumps(record).encode("ascii"), self.addr)
            self.sent += 1
        except OSError:
            self.errors += 1  # nobody listening (ICMP refused): a viewer may start later

    def close(self) -> None:
        self._sock.close()


def monitor_line(frame: TelemetryFrame, v_out_v: float | None) -> str:
    """One line of the terminal view."""
    faults = ",".join(fault_names(frame.faults)) or "none"
    lock = LOCK_NAMES[frame.lock] if 0 <= frame.lock < len(LOCK_NAMES) else str(frame.lock)
    v_out = "" if v_out_v is None else f"  v_out {v_out_v:+.3f} V"
    return (
        f"tick {frame.tick:>9}  theta {math.degrees(frame.theta_rad):6.1f} deg "
        f"({frame.theta_rad:.3f} rad)  f {frame.freq_hz:+.3f} Hz  "
        f"B ({frame.bx_ut:+8.1f}, {frame.by_ut:+8.1f}) µT  "
        f"v_cmd {frame.v_cmd_v:+.3f} V{v_out}  lock {lock}  faults {faults}"
    )


def bar(value: float, lo: float, hi: float, width: int = 30) -> str:
    """A text gauge: where value sits in [lo, hi]."""
    frac = 0.0 if hi == lo else min(1.0, max(0.0, (value - lo) / (hi - lo)))
    pos = round(frac * (width - 1))
    return "[" + "".join("|" if i == pos else "-" for i in range(width)) + "]"


def monitor_screen(frame: TelemetryFrame, v_out_v: float | None, header: str) -> str:
    """The full-screen terminal view (redrawn in place on a terminal)."""
    faults = ",".join(fault_names(frame.faults)) or "none"
    lock = LOCK_NAMES[frame.lock] if 0 <= frame.lock < len(LOCK_NAMES) else str(frame.lock)
    deg = math.degrees(frame.theta_rad)
    lines = [
        header,
        "",
        f"  magnet angle {deg:6.1f} deg   {bar(deg, 0.0, 360.0)}  {frame.freq_hz:+.3f} Hz",
        f"  field bx {frame.bx_ut:+9.1f} µT   by {frame.by_ut:+9.1f} µT",
        f"  v_cmd    {frame.v_cmd_v:+6.3f} V     {bar(frame.v_cmd_v, -3.0, 3.0)}",
    ]
    if v_out_v is not None:
        lines.append(f"  v_out    {v_out_v:+6.3f} V     {bar(v_out_v, -3.0, 3.0)}")
    lines += [
        f"  lock {lock:<10} faults {faults}",
        f"  tick {frame.tick}  seq {frame.seq}  dac_code {frame.dac_code}",
        "",
        "  Ctrl-C ends the view (the law keeps running; `meeso off` stops it)",
    ]
    return "\n".join(lines)


def write_mat(path: Path, meta: dict[str, str], cols: dict[str, list[float]]) -> Path:
    """A telemetry log as a MATLAB .mat file: one column vector per field, plus `meta`
    (the CSV header's key/value pairs) and `params` (the device's parameters)."""
    import numpy as np
    import scipy.io

    def key(name: str) -> str:
        return "".join(c if c.isalnum() else "_" for c in name)

    data: dict[str, Any] = {
        key(n): np.asarray(v, dtype=float).reshape(-1, 1) for n, v in cols.items()
    }
    params = {key(k[len("param ") :]): v for k, v in meta.items() if k.startswith("param ")}
    data["params"] = params
    data["meta"] = {key(k): v for k, v in meta.items() if not k.startswith("param ")}
    scipy.io.savemat(path, data, do_compression=True, long_field_names=True)
    return path
