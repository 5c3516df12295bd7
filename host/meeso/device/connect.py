"""`connect`: open a port, identify the board, hand back a Rig (meeso.connect)."""

from __future__ import annotations

from typing import TextIO

from .ports import resolve_port
from .rig import ResetCallback, Rig
from .transport import Transport


def connect(
    port: str = "auto",
    *,
    timeout_s: float = 1.0,
    retries: int = 2,
    reapply: bool = False,
    on_reset: ResetCallback | None = None,
    exclusive: bool = True,
    trace: TextIO | None = None,
) -> Rig:
    """Open the board, identify it (checks proto=1) and return a Rig (a context manager).

    port: "auto" (the one Arduino Due's native port), a device path, a pty, or
    any pyserial URL (socket://host:port, loop://). trace: a text file that
    receives every line sent (>) and received (<) with a timestamp.
    """
    device = resolve_port(port)
    transport = Transport(device, exclusive=exclusive, trace=trace)
    rig = Rig(transport, timeout_s=timeout_s, retries=retries, reapply=reapply, on_reset=on_reset)
    try:
        rig.identify()
    except BaseException:
        rig.close()
        raise
    return rig
