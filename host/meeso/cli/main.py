"""`meeso`: command line for the MEESo rig controller and its virtual bench.

Exit codes: 0 ok, 1 device error (the board refused, a fit failed),
2 usage error, 3 connection problem (no board, busy port, timeout, lost
port, protocol mismatch), 130 interrupted.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import ConnectionProblem, MeesoError, UsageError
from . import bench, calib, device, record, selftest, table
from .common import (
    EXIT_CONNECTION,
    EXIT_DEVICE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    add_connection_options,
    common_options,
)

EPILOG = """\
examples:
  meeso ports                               list Arduino Due ports
  meeso info                                identify the board (auto-detected port)
  meeso square --amplitude 3 --phase 270    the paper's square law, phi = 3pi/2
  meeso table law.csv --phase 0             any V(theta): upload a table and run it
  meeso delay --samples 250                 the paper's experiment (Eq. 13)
  meeso stream --duration 10 --rate 1000 --out run.csv --plot
  meeso calibrate sensor --revolutions 3
  meeso selftest --dummy-load               output self-test over the read-back (IPMC off!)
  meeso monitor                             live terminal view (angle, field, volts, lock, faults)
  meeso bench                               virtual bench on a pty (found by --port auto)
  meeso bench magnet --hz 0 --angle-deg 0   hold the bench's magnet still (practise calibrate zero)
  meeso --port /dev/ttyACM1 info            connection options go before or after the command
  meeso sim table1 --trials 5 --out build/demo

exit codes: 0 ok, 1 device error, 2 usage, 3 connection problem
"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="meeso",
        description="Drive the MEESo rig (magnet-following IPMC voltage laws on an Arduino Due), "
        "record and plot telemetry, calibrate, flash, and run the virtual bench and simulator.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"meeso {__version__}")
    parser.add_argument("--verbose", "-v", action="store_true", help="log protocol details")
    add_connection_options(parser, defaults=True)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    common = common_options()
    device.add_parsers(sub, common)
    table.add_parsers(sub, common)
    record.add_parsers(sub, common)
    calib.add_parsers(sub, common)
    bench.add_parsers(sub, common)
    selftest.add_parsers(sub, common)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING,
        format="meeso: %(message)s",
    )
    # Ctrl-C (SIGINT) is how `stream`, `record` and `bench` are stopped, and they finish
    # their files when it comes. A shell starts a background job (`meeso bench &`) with
    # SIGINT ignored, and Python then never raises KeyboardInterrupt, so `kill -INT` from
    # a script would leave the command running: take SIGINT back in every case.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        code: int = args.func(args)
        return code
    except UsageError as exc:
        print(f"meeso: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ConnectionProblem as exc:
        print(f"meeso: {exc}", file=sys.stderr)
        return EXIT_CONNECTION
    except MeesoError as exc:
        print(f"meeso: {exc}", file=sys.stderr)
        return EXIT_DEVICE
    except KeyboardInterrupt:
        print("meeso: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # `meeso params --json | head`: the reader left; nothing more to say
        sys.stderr.close()
        return EXIT_OK


if __name__ == "__main__":
    raise SystemExit(main())
