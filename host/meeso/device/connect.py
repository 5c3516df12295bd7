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
    keep_running: bool = False,
    host_timeout_ms: int = 1000,
) -> Rig:
    """Open the board, identify it (checks proto=1) and return a Rig (a context manager).

    port: "auto" (the one Arduino Due's native port), a device path, a pty, or
    any pyserial URL (socket://host:port, loop://). trace: a text file that
    receives every line sent (>) and received (<) with a timestamp.

    Safe by default (docs/safety.md): leaving the `with` block (or close()) turns
    the output OFF and the telemetry off, also on an exception or Ctrl-C; while
    the session is open the firmware's host timeout is armed (host_timeout_ms,
    if the device has none) and fed by a background ping, so a killed client
    still leaves the rig OFF within about that time. keep_running=True changes
    nothing on the device: the law keeps running after the script ends.
    """
    device = resolve_port(port)
    transport = Transport(device, exclusive=exclusive, trace=trace)
    rig = Rig(transport, timeout_s=timeout_s, retries=retries, reapply=reapply, on_reset=on_reset)
    try:
        rig.identify()
        if not keep_running:
            rig.safe_exit = True
            rig.guard_host_loss(host_timeout_ms)
    except BaseException:
        rig.close()
        raise
    return rig
