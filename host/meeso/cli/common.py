"""What every CLI command shares: options, connecting, output, progress."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..rig import ResetCallback, Rig

EXIT_OK = 0
EXIT_DEVICE = 1
EXIT_USAGE = 2
EXIT_CONNECTION = 3
EXIT_INTERRUPTED = 130


def common_options() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(add_help=False)
    g = p.add_argument_group("connection and output")
    g.add_argument(
        "--port",
        default="auto",
        help="serial port, pty or pyserial URL (socket://host:port); default: auto-detect the Due",
    )
    g.add_argument(
        "--timeout", type=float, default=1.0, metavar="S", help="reply timeout per try (default 1)"
    )
    g.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
    g.add_argument("--quiet", "-q", action="store_true", help="no progress messages on stderr")
    g.add_argument(
        "--trace", metavar="FILE", help="append every line sent/received (timestamped) to FILE"
    )
    return p


def connect(
    args: argparse.Namespace, *, reapply: bool = False, on_reset: ResetCallback | None = None
) -> Rig:
    from .. import connect as _connect

    trace = None
    if getattr(args, "trace", None):
        # lives as long as the process: a CLI command is one connection
        trace = open(args.trace, "a", encoding="ascii")  # noqa: SIM115
    port = args.port
    if port == "auto":
        from ..ports import bench_links, resolve_port

        port = resolve_port("auto")
        if port in {str(link) for link in bench_links()}:
            print(f"note: no Due attached; using the virtual bench at {port}", file=sys.stderr)
    return _connect(port, timeout_s=args.timeout, reapply=reapply, on_reset=on_reset, trace=trace)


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
