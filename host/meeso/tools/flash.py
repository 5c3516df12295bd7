"""`meeso flash`: upload the firmware with arduino-cli, or bossac directly.

arduino-cli does the whole job (compile is separate: `make firmware`). With
only bossac, the board must first be put in its bootloader: opening the port
at 1200 baud and closing it does that on a Due, on purpose, here and nowhere
else in meeso (it erases the flash: that is the point of flashing).
"""

from __future__ import annotations

import shutil
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

from ..errors import MeesoError, UsageError

REPO = Path(__file__).resolve().parents[3]
SKETCH = REPO / "firmware"
DEFAULT_FQBN = "arduino:sam:arduino_due_x"  # native USB port


class FlashError(MeesoError):
    pass


def arduino_cli_command(port: str, fqbn: str, sketch: Path = SKETCH) -> list[str]:
    return ["arduino-cli", "upload", "--fqbn", fqbn, "--port", port, "--verbose", str(sketch)]


def bossac_command(port: str, binary: Path, native_usb: bool) -> list[str]:
    # The pattern of the SAM core's platform.txt: -e erase, -w write, -v verify,
    # -b boot from flash, -R reset afterwards.
    name = port.removeprefix("/dev/")
    usb = "true" if native_usb else "false"
    return ["bossac", f"--port={name}", "-U", usb, "-e", "-w", "-v", "-b", str(binary), "-R"]


def touch_1200(port: str, say: Callable[[str], None]) -> None:
    import serial

    say(f"opening {port} at 1200 baud to enter the Due's bootloader (this erases the firmware)")
    try:
        ser = serial.Serial(port, 1200)
        ser.dtr = False
        ser.close()
    except (serial.SerialException, OSError) as exc:
        raise FlashError(f"could not open {port} at 1200 baud: {exc}") from exc
    time.sleep(0.5)  # the ROM bootloader takes a moment to enumerate


def flash(
    port: str,
    *,
    fqbn: str = DEFAULT_FQBN,
    binary: Path | None = None,
    tool: str = "auto",
    say: Callable[[str], None] = print,
    run: Callable[[list[str]], int] | None = None,
) -> list[str]:
    """Upload; returns the command run. `run` is injectable for tests."""
    runner = run or (lambda cmd: subprocess.call(cmd))
    have_cli = shutil.which("arduino-cli") is not None
    have_bossac = shutil.which("bossac") is not None
    if tool == "auto":
        tool = "arduino-cli" if have_cli and binary is None else "bossac" if have_bossac else ""
        if not tool:
            raise FlashError(
                "neither arduino-cli nor bossac is installed; install arduino-cli with the "
                "arduino:sam core (arduino-cli core install arduino:sam), or bossac, and retry"
            )
    if tool == "arduino-cli":
        if not have_cli:
            raise FlashError("arduino-cli is not installed (https://arduino.github.io/arduino-cli)")
        cmd = arduino_cli_command(port, fqbn)
    elif tool == "bossac":
        if not have_bossac:
            raise FlashError("bossac is not installed (Debian: apt install bossa-cli)")
        if binary is None or not binary.is_file():
            raise UsageError(
                "bossac needs the compiled firmware: pass --bin FILE.bin (make firmware)"
            )
        touch_1200(port, say)
        cmd = bossac_command(port, binary, native_usb=not fqbn.endswith("_dbg"))
    else:
        raise UsageError(f"unknown flash tool {tool!r}: use arduino-cli or bossac")
    say("running: " + " ".join(cmd))
    rc = runner(cmd)
    if rc != 0:
        raise FlashError(f"{cmd[0]} failed with exit code {rc}; see its output above")
    return cmd
