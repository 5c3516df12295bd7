"""Every error the meeso host raises, each with a message a person can act on.

The CLI maps the classes to exit codes: DeviceError -> 1, UsageError -> 2,
ConnectionProblem (and subclasses) -> 3.
"""

from __future__ import annotations

from collections.abc import Sequence

from . import contract


class MeesoError(Exception):
    """Base class of every meeso error."""


class TableMismatchError(MeesoError):
    """The table the device reads back is not the one uploaded (CRC or values)."""


class UsageError(MeesoError):
    """The caller asked for something that cannot be done as asked."""


class MalformedLine(MeesoError):  # noqa: N818 - reads better at call sites than MalformedLineError
    """A line from the device could not be parsed (bad CRC, unknown tag, bad field)."""

    def __init__(self, reason: str, line: str = "") -> None:
        self.reason = reason
        self.line = line
        shown = line if len(line) <= 80 else line[:77] + "..."
        super().__init__(f"malformed line from the device ({reason}): {shown!r}")


class LineCrcError(MalformedLine):
    """A line from the device failed its CRC check: it was corrupted on the way (noise on
    the link, a reset in the middle of the line). Its content cannot be trusted."""

    def __init__(self, line_crc: str, content_crc: int, line: str) -> None:
        self.line_crc = line_crc
        self.content_crc = content_crc
        super().__init__(
            f"CRC mismatch: the line says {line_crc}, its content gives {content_crc:04X}; "
            "it was corrupted on the way",
            line,
        )


class ConnectionProblem(MeesoError):  # noqa: N818 - a category, not one error
    """Anything that keeps the host from talking to a board."""


class NoBoardError(ConnectionProblem):
    def __init__(self, detail: str = "") -> None:
        msg = (
            "no Arduino Due found (looked for USB 2341:003E/003D); plug it in or pass --port "
            "(no board at hand? `meeso bench` starts the virtual bench)"
        )
        if detail:
            msg += f" ({detail})"
        super().__init__(msg)


class SeveralBoardsError(ConnectionProblem):
    def __init__(self, devices: Sequence[str], what: str = "Arduino Due boards") -> None:
        self.devices = list(devices)
        listing = ", ".join(self.devices)
        super().__init__(f"several {what} found: {listing}; pass --port to pick one")


class PortBusyError(ConnectionProblem):
    def __init__(self, port: str, detail: str = "") -> None:
        self.port = port
        msg = (
            f"serial port {port} is busy (another program has it open, e.g. a serial monitor "
            "or another meeso); close that program and retry"
        )
        if detail:
            msg += f" [{detail}]"
        super().__init__(msg)


class PortOpenError(ConnectionProblem):
    def __init__(self, port: str, detail: str) -> None:
        self.port = port
        super().__init__(
            f"cannot open serial port {port}: {detail}; check the path and your permissions "
            "(on Linux: membership of the 'dialout' group)"
        )


class ConnectionLost(ConnectionProblem):
    def __init__(self, port: str, detail: str = "") -> None:
        self.port = port
        msg = f"the serial port {port} went away (board unplugged or re-enumerated)"
        if detail:
            msg += f": {detail}"
        super().__init__(msg + "; reconnect the board and run the command again")


SERIAL_TIMEOUT_ADVICE = (
    "is the meeso firmware running on this port? (try `meeso info`, or `meeso flash`)"
)


class ReplyTimeout(ConnectionProblem, TimeoutError):  # noqa: N818
    def __init__(
        self, request: str, timeout_s: float, attempts: int, advice: str = SERIAL_TIMEOUT_ADVICE
    ) -> None:
        self.request = request
        self.timeout_s = timeout_s
        self.attempts = attempts
        super().__init__(
            f"no reply to {request!r} within {timeout_s:g} s ({attempts} attempt(s)); {advice}"
        )


class ProtocolMismatchError(ConnectionProblem):
    def __init__(self, device_proto: str, host_proto: int) -> None:
        self.device_proto = device_proto
        self.host_proto = host_proto
        super().__init__(
            f"the board speaks meeso protocol {device_proto}, this host speaks {host_proto}; "
            "flash matching firmware: meeso flash"
        )


class DeviceError(MeesoError):
    """The device answered with a coded error (`err <code> <NAME> <detail>`).

    `device_error` picks the subclass by the code (docs/protocol.md, "Replies"); a code
    this host does not know gives a plain DeviceError. The device's state is unchanged
    after any error reply.
    """

    CODE = 0  # the subclasses' wire code (the contract's)

    def __init__(self, code: int, name: str, detail: str, request: str = "") -> None:
        self.code = code
        self.name = name
        self.detail = detail
        self.request = request
        where = f" (request {request!r})" if request else ""
        msg = f"device refused{where}: {name} ({code}) {detail}".rstrip()
        hint = contract.ERROR_HINTS.get(contract.ERROR_NAMES.get(code, ""), "")
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)


class UnknownNameError(DeviceError):
    """E_UNKNOWN: unknown command or parameter name."""

    CODE = contract.E_UNKNOWN


class ArgumentError(DeviceError):
    """E_ARG: malformed or missing argument."""

    CODE = contract.E_ARG


class OutOfRangeError(DeviceError):
    """E_RANGE: a value out of its range (the detail gives the allowed one)."""

    CODE = contract.E_RANGE


class BusyError(DeviceError):
    """E_BUSY: the previous change had not reached the control tick yet (the client
    retries it; this is raised only when the device stayed busy)."""

    CODE = contract.E_BUSY


class FaultActiveError(DeviceError):
    """E_FAULT: refused while a fault is active (reserved in protocol 1)."""

    CODE = contract.E_FAULT


class RequestCrcError(DeviceError):
    """E_CRC: the device found the request's CRC wrong (corrupted on the way there)."""

    CODE = contract.E_CRC


class LineTooLongError(DeviceError):
    """E_TOOLONG: the request line exceeded the device's limit."""

    CODE = contract.E_TOOLONG


class ReadOnlyError(DeviceError):
    """E_READONLY: the parameter cannot be set with `set`."""

    CODE = contract.E_READONLY


class TableUploadError(DeviceError):
    """E_TABLE: a table upload was refused (none open, incomplete, CRC differs); the
    running table is unchanged."""

    CODE = contract.E_TABLE


class CalSaveError(DeviceError):
    """E_SAVE: the calibration was not saved (the output is not OFF, the board has no
    calibration flash, or the write failed); what a boot loads is unchanged."""

    CODE = contract.E_SAVE


DEVICE_ERRORS: dict[int, type[DeviceError]] = {
    cls.CODE: cls
    for cls in (
        UnknownNameError,
        ArgumentError,
        OutOfRangeError,
        BusyError,
        FaultActiveError,
        RequestCrcError,
        LineTooLongError,
        ReadOnlyError,
        TableUploadError,
        CalSaveError,
    )
}


def device_error(code: int, name: str, detail: str, request: str = "") -> DeviceError:
    """The exception for an error reply, chosen by its code (never by its name or text)."""
    return DEVICE_ERRORS.get(code, DeviceError)(code, name, detail, request)
