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

from ..errors import NoBoardError, SeveralBoardsError, UsageError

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
    """Where the first `meeso bench` publishes its pty, so `--port auto` finds it."""
    base = os.environ.get("XDG_RUNTIME_DIR") or tempfile.gettempdir()
    return Path(base) / f"meeso-bench-{os.getuid()}"


MAX_BENCHES = 9


def bench_links() -> list[Path]:
    """Every link a bench may publish: meeso-bench-<uid>, then meeso-bench-<uid>-2, -3, ..."""
    first = bench_link_path()
    return [first] + [first.with_name(f"{first.name}-{n}") for n in range(2, MAX_BENCHES + 1)]


def pid_path(link: Path) -> Path:
    return link.with_name(link.name + ".pid")


def control_path(link: Path) -> Path:
    """The bench's control socket (`meeso bench magnet` talks to it)."""
    return link.with_name(link.name + ".sock")


@dataclass(frozen=True)
class BenchInfo:
    link: str
    pty: str
    pid: int
    control: str | None

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def _live_bench(link: Path) -> BenchInfo | None:
    """The bench published at link, if its process is still alive.

    Both checks matter: a bench that died leaves a link to a pty number the
    system may since have given to someone's terminal."""
    try:
        pid = int(pid_path(link).read_text().strip())
        os.kill(pid, 0)
        target = os.readlink(link)
    except (OSError, ValueError):
        return None
    if not Path(target).exists():
        return None
    ctl = control_path(link)
    return BenchInfo(str(link), target, pid, str(ctl) if ctl.exists() else None)


def running_benches() -> list[BenchInfo]:
    """Every live published virtual bench, the first-published first."""
    return [b for b in (_live_bench(link) for link in bench_links()) if b is not None]


def running_bench() -> str | None:
    """The published virtual bench's port, if exactly one runs (else None)."""
    benches = running_benches()
    return benches[0].link if len(benches) == 1 else None


def claim_bench_link() -> Path:
    """The first bench link no live bench holds, its pid file written for this process.

    The pid file is created exclusively, so two benches starting at once never
    take the same link; one left by a dead bench is taken over."""
    for link in bench_links():
        pid_file = pid_path(link)
        for _ in range(2):
            try:
                fd = os.open(pid_file, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                if _pid_alive(pid_file):
                    break  # a live bench holds it: try the next name
                pid_file.unlink(missing_ok=True)  # stale: its bench died
                continue
            with os.fdopen(fd, "w") as f:
                f.write(f"{os.getpid()}\n")
            return link
    raise UsageError(
        f"{MAX_BENCHES} virtual benches already run ({bench_links()[0]}...); stop one, "
        "or give this one its own --link PATH"
    )


def _pid_alive(pid_file: Path) -> bool:
    try:
        os.kill(int(pid_file.read_text().strip()), 0)
    except (OSError, ValueError):
        return False
    return True


def release_bench_link(link: Path) -> None:
    """Remove what claim_bench_link and the bench published (only if still ours)."""
    pid_file = pid_path(link)
    try:
        mine = int(pid_file.read_text().strip()) == os.getpid()
    except (OSError, ValueError):
        mine = False
    if mine:
        pid_file.unlink(missing_ok=True)
        control_path(link).unlink(missing_ok=True)


def resolve_port(port: str = "auto", *, allow_bench: bool = True) -> str:
    """`auto` -> the one Due's native port (or its programming port), else a running
    virtual bench (unless allow_bench is False); any other `port` unchanged."""
    if port != "auto":
        return port
    found = list_ports()
    if not found:
        benches = running_benches() if allow_bench else []
        if len(benches) > 1:
            raise SeveralBoardsError(
                [f"{b.link} (pid {b.pid})" for b in benches], what="virtual benches"
            )
        if benches:
            return benches[0].link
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
