"""`calibrate sensor` and `calibrate output`."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

from ..device.rig import Rig
from ..errors import UsageError
from .common import EXIT_OK, Progress, connect, emit


def _ask_volts(prompt: str) -> float:
    while True:
        sys.stdout.write(prompt + ": ")
        sys.stdout.flush()
        line = sys.stdin.readline()
        if not line:
            print()
            raise UsageError("no answer (end of input); pass --measured=V1,V2 instead")
        text = line.strip()
        if not sys.stdin.isatty():
            print(text)  # an answer piped in is not echoed: keep the transcript on its lines
        try:
            return float(text)
        except ValueError:
            print(f"{text!r} is not a number of volts, e.g. -1.98")


def _asker(progress: Progress) -> Callable[[str], float]:
    def ask(prompt: str) -> float:
        progress.done()  # end the progress line: the prompt gets a line of its own
        return _ask_volts(prompt)

    return ask


def _measured(text: str) -> tuple[float, float]:
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("expected two volts, e.g. --measured=-1.98,2.03") from None
    return a, b


def _save_after(rig: Rig, args: argparse.Namespace) -> tuple[dict[str, Any], str]:
    """`--save`: the calibration just written into the board's flash (`meeso params --save`)."""
    if not args.save:
        return {}, ""
    seq = rig.save()
    return {"cal_seq": seq}, f"\n  saved in flash as record {seq}; the next boot loads it"


def _refuse_save_dry_run(args: argparse.Namespace) -> None:
    if args.save and args.dry_run:
        raise UsageError("--save stores what was written; leave out --dry-run")


def cmd_cal_sensor(args: argparse.Namespace) -> int:
    from ..tools.calibrate import calibrate_sensor  # numpy only when calibrating: a fast CLI

    _refuse_save_dry_run(args)
    progress = Progress(args)
    with connect(args) as rig:
        result = calibrate_sensor(
            rig,
            duration_s=args.duration,
            revolutions=args.revolutions,
            magnet_sense=-1 if args.negative else 1,
            zero_now=args.zero_now,
            write=not args.dry_run,
            progress=progress,
        )
        saved, saved_text = _save_after(rig, args)
    progress.done()
    r = result
    text = (
        f"sensor calibration from {r.points} samples over {r.revolutions:.2f} revolution(s): "
        f"RMS residual {r.residual_rms:.4f}\n"
        f"  offset ({r.offset_x_ut:.1f}, {r.offset_y_ut:.1f}) uT\n"
        f"  W [[{r.w_xx:.6g}, {r.w_xy:.6g}], [{r.w_yx:.6g}, {r.w_yy:.6g}]] 1/uT"
    )
    if r.zero_rad is not None:
        text += f"\n  zero_rad {r.zero_rad:.4f}"
    text += "\n  " + ("not written (--dry-run)" if args.dry_run else "written to the device")
    emit(args, {**result.as_dict(), **saved}, text + saved_text)
    return EXIT_OK


def cmd_cal_zero(args: argparse.Namespace) -> int:
    from ..tools.calibrate import calibrate_zero

    _refuse_save_dry_run(args)
    with connect(args) as rig:
        r = calibrate_zero(rig, magnet_angle_deg=args.angle, write=not args.dry_run)
        saved, saved_text = _save_after(rig, args)
    emit(
        args,
        {**r.as_dict(), **saved},
        f"zero: field ({r.bx_ut:.1f}, {r.by_ut:.1f}) uT over {r.samples} samples reads as "
        f"{args.angle:g} deg with cal.zero_rad {r.zero_rad:.4f} "
        + ("(not written: --dry-run)" if args.dry_run else "(written)")
        + saved_text,
    )
    return EXIT_OK


def cmd_cal_output(args: argparse.Namespace) -> int:
    from ..tools.calibrate import calibrate_output

    if args.measured is None and args.json:
        raise UsageError("--json needs --measured V1,V2 (no interactive prompts)")
    progress = Progress(args)
    points = (args.low, args.high)
    with connect(args) as rig:
        result = calibrate_output(
            rig,
            ask=None if args.measured is not None else _asker(progress),
            measured=args.measured,
            points_v=points,
            progress=progress,
        )
        saved, saved_text = _save_after(rig, args)
    progress.done()
    r = result
    emit(
        args,
        {**r.as_dict(), **saved},
        f"output calibration: code {r.code_a} -> {r.volts_a:+.4f} V, code {r.code_b} -> "
        f"{r.volts_b:+.4f} V (written; output left OFF)" + saved_text,
    )
    return EXIT_OK


_SAVE_HELP = (
    "then store the calibration in the board's flash (as `meeso params --save`; output OFF)"
)


def add_parsers(sub: argparse._SubParsersAction[Any], common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("calibrate", help="sensor ellipse fit or output two-point calibration")
    csub = p.add_subparsers(dest="what", required=True, metavar="{sensor,zero,output}")

    s = csub.add_parser(
        "sensor",
        parents=[common],
        help="fit the field ellipse over >= 1 revolution and write cal.*",
        description="Turn the magnet steadily while this records the raw field, fits an "
        "ellipse (offset + whitening W) and writes cal.offset_*, cal.w_*.",
    )
    s.add_argument("--duration", type=float, default=3.0, metavar="S", help="seconds (default 3)")
    s.add_argument(
        "--revolutions", type=float, metavar="N", help="stop after N turns instead of a time"
    )
    s.add_argument(
        "--negative",
        action="store_true",
        help="the magnet turns in the negative sense (default: positive, the drive sense)",
    )
    s.add_argument(
        "--zero-now",
        action="store_true",
        help="also set cal.zero_rad so the angle at the end reads 0 (magnet at its 0 mark)",
    )
    s.add_argument("--dry-run", action="store_true", help="fit and report, write nothing")
    s.add_argument("--save", action="store_true", help=_SAVE_HELP)
    s.set_defaults(func=cmd_cal_sensor)

    z = csub.add_parser(
        "zero",
        parents=[common],
        help="with the magnet held at its 0 mark, set cal.zero_rad",
        description="Hold the actuation magnet still with its dipole along +x (or at --angle) and "
        "run this after `calibrate sensor`: it sets cal.zero_rad so the device reads that angle.",
    )
    z.add_argument(
        "--angle", type=float, default=0.0, metavar="DEG", help="the magnet's angle now (default 0)"
    )
    z.add_argument("--dry-run", action="store_true", help="compute and report, write nothing")
    z.add_argument("--save", action="store_true", help=_SAVE_HELP)
    z.set_defaults(func=cmd_cal_zero)

    o = csub.add_parser(
        "output",
        parents=[common],
        help="two-point DAC -> amplifier calibration, writes out.cal_*",
        description="Sets two voltages under the present calibration; you measure each at the "
        "IPMC terminals (interactively, or give --measured). Leaves the output OFF.",
    )
    o.add_argument(
        "--measured",
        type=_measured,
        metavar="V1,V2",
        help="the two meter readings, e.g. --measured=-1.98,2.03",
    )
    o.add_argument("--low", type=float, default=-2.0, metavar="V", help="first point (default -2)")
    o.add_argument("--high", type=float, default=2.0, metavar="V", help="second point (default 2)")
    o.add_argument("--save", action="store_true", help=_SAVE_HELP)
    o.set_defaults(func=cmd_cal_output)
