"""Finding the Arduino Due among the serial ports (by USB VID:PID).

The Due shows up as two ports: the native USB port (SAM3X itself, PID 003E),
which does not reset on open and carries ~10x more than the programming port
(ATmega16U2 bridge, PID 003D). `auto` therefore prefers the native port.
Nothing here opens a port.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from serial.tools import list_ports as _serial_ports

from ..errors import NoBoardError, SeveralBoardsError

VENDORS = (0x2341, 0x2A03)  # Arduino LLC and Arduino SRL
PID_NATIVE = 0x003E
PID_PROGRAMMING = 0x003D


@dataclass(frozen=True)
class DuePort:
    device: str
    kind: str  # "native" or "programming"
    vid: int
    pid: int
    serial_number: str | None
    location: str | None
    description: str

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["usb"] = f"{self.vid:04X}:{self.pid:04X}"
        return d


def _kind(vid: int | None, pid: int | None) -> str | None:
    if vid not in VENDORS:
        return None
    if pid == PID_NATIVE:
        return "native"
    if pid == PID_PROGRAMMING:
        return "programming"
    return None


def list_ports() -> list[DuePort]:
    """Every Due port on this machine, native ports first."""
    found: list[DuePort] = []
    for info in _serial_ports.comports():
        kind = _kind(getattr(info, "vid", None), getattr(info, "pid", None))
        if kind is None:
            continue
        found.append(
            DuePort(
                device=info.device,
                kind=kind,
                vid=int(info.vid),
                pid=int(info.pid),
                serial_number=getattr(info, "serial_number", None),
                location=getattr(info, "location", None),
                description=str(getattr(info, "description", "") or ""),
            )
        )
    found.sort(key=lambda p: (p.kind != "native", p.device))
    return found


def bench_link_path() -> Path:
    """Where `meeso bench` publishes its pty, so `--port auto` finds it."""
    base = os.environ.get("XDG_RUNTIME_DIR") or tempfile.gettempdir()
    return Path(base) / f"meeso-bench-{os.getuid()}"


def running_bench() -> str | None:
    """The published virtual bench's port, if its process is still alive.

    Both checks matter: a bench that died leaves a link to a pty number the
    system may since have given to someone's terminal."""
    link = bench_link_path()
    pid_file = link.with_suffix(".pid")
    try:
        pid = int(pid_file.read_text().strip())
        os.kill(pid, 0)
        target = os.readlink(link)
    except (OSError, ValueError):
        return None
    return str(link) if Path(target).exists() else None


def resolve_port(port: str = "auto", *, allow_bench: bool = True) -> str:
    """`auto` -> the one Due's native port (or its programming port), else a running
    virtual bench (unless allow_bench is False); any other `port` unchanged."""
    if port != "auto":
        return port
    found = list_ports()
    if not found:
        bench = running_bench() if allow_bench else None
        if bench is not None:
            return bench
        raise NoBoardError()
    native = [p for p in found if p.kind == "native"]
    programming = [p for p in found if p.kind == "programming"]
    if len(native) > 1:
        raise SeveralBoardsError([f"{p.device} (native)" for p in native])
    if len(native) == 1:
        # A native and a programming port side by side are taken to be one
        # board with both cables in; the native port is the better link.
        return native[0].device
    if len(programming) > 1:
        raise SeveralBoardsError([f"{p.device} (programming)" for p in programming])
    return programming[0].device
