"""What every CLI command shares: options, connecting, output, progress."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..device.rig import ResetCallback, Rig

EXIT_OK = 0
EXIT_DEVICE = 1
EXIT_USAGE = 2
EXIT_CONNECTION = 3
EXIT_INTERRUPTED = 130


CONNECTION_DEFAULTS: dict[str, Any] = {
    "port": "auto",
    "timeout": 1.0,
    "json": False,
    "quiet": False,
    "trace": None,
}


def add_connection_options(parser: argparse.ArgumentParser, *, defaults: bool) -> None:
    """--port/--timeout/--json/--quiet/--trace, given before or after the sub-command.

    The top-level parser holds the defaults; each sub-command's copy has none
    (SUPPRESS), so `meeso --port X info` is not undone by the sub-command's
    default and `meeso info --port X` still works."""

    def d(name: str) -> Any:
        return CONNECTION_DEFAULTS[name] if defaults else argparse.SUPPRESS

    g = parser.add_argument_group("connection and output (before or after the command)")
    g.add_argument(
        "--port",
        default=d("port"),
        help="serial port, pty or pyserial URL (socket://host:port); default: auto-detect the "
        "Due, else a running meeso bench",
    )
    g.add_argument(
        "--timeout",
        type=float,
        default=d("timeout"),
        metavar="S",
        help="reply timeout per try (default 1)",
    )
    g.add_argument(
        "--json", action="store_true", default=d("json"), help="print machine-readable JSON"
    )
    g.add_argument(
        "--quiet",
        "-q",
        action="store_true",
        default=d("quiet"),
        help="no progress messages on stderr",
    )
    g.add_argument(
        "--trace",
        metavar="FILE",
        default=d("trace"),
        help="append every line sent/received (timestamped) to FILE",
    )


def common_options() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(add_help=False)
    add_connection_options(p, defaults=False)
    return p


def connect(
    args: argparse.Namespace,
    *,
    reapply: bool = False,
    on_reset: ResetCallback | None = None,
    keep_running: bool = True,
) -> Rig:
    from ..device.connect import connect as _connect

    trace = None
    if getattr(args, "trace", None):
        # lives as long as the process: a CLI command is one connection
        trace = open(args.trace, "a", encoding="ascii")  # noqa: SIM115
    port = args.port
    if port == "auto":
        from ..device.ports import bench_links, resolve_port

        port = resolve_port("auto")
        if port in {str(link) for link in bench_links()}:
            print(f"note: no Due attached; using the virtual bench at {port}", file=sys.stderr)
    # CLI commands are one-shot tools: they leave the rig as they set it and say so
    # (keep_running=False: a command that must end OFF, with the host timeout armed)
    return _connect(
        port,
        timeout_s=args.timeout,
        reapply=reapply,
        on_reset=on_reset,
        trace=trace,
        keep_running=keep_running,
    )


def emit(args: argparse.Namespace, data: dict[str, Any], text: str) -> None:
    """JSON (with --json) or the human text on stdout."""
    if getattr(args, "json", False):
        print(json.dumps(data, sort_keys=False, default=str))
    else:
        print(text)


class Progress:
    """One overwritten status line on stderr (only on a terminal, unless forced)."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.enabled = not getattr(args, "quiet", False)
        self.tty = sys.stderr.isatty()
        self._width = 0

    def __call__(self, message: str) -> None:
        if not self.enabled:
            return
        if self.tty:
            pad = max(0, self._width - len(message))
            sys.stderr.write("\r" + message + " " * pad)
            self._width = len(message)
        else:
            sys.stderr.write(message + "\n")
        sys.stderr.flush()

    def done(self) -> None:
        if self.enabled and self.tty and self._width:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self._width = 0
