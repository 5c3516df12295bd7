"""Finding the Arduino Due among the serial ports (by USB VID:PID).

The Due shows up as two ports: the native USB port (SAM3X itself, PID 003E),
which does not reset on open and carries ~10x more than the programming port
(ATmega16U2 bridge, PID 003D). `auto` therefore prefers the native port.
Nothing here opens a port.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from serial.tools import list_ports as _serial_ports

from .errors import NoBoardError, SeveralBoardsError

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


def resolve_port(port: str = "auto") -> str:
    """`auto` -> the one Due's native port (or its programming port); else `port` unchanged."""
    if port != "auto":
        return port
    found = list_ports()
    if not found:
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
