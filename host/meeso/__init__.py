"""meeso: host library and CLI for the MEESo robot rig controller.

import meeso
with meeso.connect("auto") as rig:
    rig.square(amplitude_v=3.0, phase_deg=270)
"""

from __future__ import annotations

from .device.connect import connect
from .device.ports import DuePort, list_ports, resolve_port
from .device.protocol import PROTO_VERSION, ErrorReply, Event, Reply, TelemetryFrame
from .device.rig import Identity, ParamInfo, ResetCallback, Rig, Status, TelemetryStream
from .device.transport import Transport
from .errors import (
    ArgumentError,
    BusyError,
    ConnectionLost,
    ConnectionProblem,
    DeviceError,
    FaultActiveError,
    LineCrcError,
    LineTooLongError,
    MalformedLine,
    MeesoError,
    NoBoardError,
    OutOfRangeError,
    PortBusyError,
    PortOpenError,
    ProtocolMismatchError,
    ReadOnlyError,
    ReplyTimeout,
    RequestCrcError,
    SeveralBoardsError,
    UnknownNameError,
    UsageError,
)

__version__ = "0.1.0"

__all__ = [
    "PROTO_VERSION",
    "ArgumentError",
    "BusyError",
    "ConnectionLost",
    "ConnectionProblem",
    "DeviceError",
    "DuePort",
    "ErrorReply",
    "Event",
    "FaultActiveError",
    "Identity",
    "LineCrcError",
    "LineTooLongError",
    "MalformedLine",
    "MeesoError",
    "NoBoardError",
    "OutOfRangeError",
    "ParamInfo",
    "PortBusyError",
    "PortOpenError",
    "ProtocolMismatchError",
    "ReadOnlyError",
    "Reply",
    "ReplyTimeout",
    "RequestCrcError",
    "ResetCallback",
    "Rig",
    "SeveralBoardsError",
    "Status",
    "TelemetryFrame",
    "TelemetryStream",
    "Transport",
    "UnknownNameError",
    "UsageError",
    "connect",
    "list_ports",
    "resolve_port",
]
