"""`meeso table FILE.csv [--phase DEG]` (upload and switch to the TABLE law) and
`meeso table --show [--plot PNG]` (what the device holds)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..device.rig import TableInfo
from ..errors import UsageError
from ..table_law import TableError, grid_deg, load_table, table_volts
from .common import EXIT_OK, connect, emit


def _info_dict(info: TableInfo, phase_deg: float | None = None) -> dict[str, Any]:
    d: dict[str, Any] = {
        "points": info.points,
        "crc": f"{info.crc:04X}",
        "angle_deg": [float(a) for a in grid_deg(info.points)],
        "volts": list(info.volts),
    }
    if phase_deg is not None:
        d["phase_deg"] = phase_deg
    return d


def _rows_text(info: TableInfo) -> str:
    rows = [
        f"  {a:8.3f} deg  {v:+.3f} V"
        for a, v in zip(grid_deg(info.points), info.volts, strict=True)
    ]
    return "\n".join(rows)


def plot_table(info: TableInfo, path: Path, phase_deg: float = 0.0) -> Path:
    """The device's table against theta + phase: its points and the law between them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    deg = np.linspace(0.0, 360.0, 1441)
    fig, ax = plt.subplots(figsize=(7, 3.6), constrained_layout=True)
    ax.plot(deg, table_volts(info.table_mv, np.deg2rad(deg), 0.0), lw=1.8, label="V(θ + phase)")
    ax.plot(grid_deg(info.points), info.volts, "o", ms=3.5, label=f"{info.points} points")
    ax.set_xlim(0, 360)
    ax.set_xticks(np.arange(0, 361, 45))
    ax.set_ylim(-3.3, 3.3)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("θ + table.phase_deg (deg)")
    ax.set_ylabel("IPMC volts")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"TABLE law on the device: CRC {info.crc:04X}, phase {phase_deg:g}°", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def cmd_table(args: argparse.Namespace) -> int:
    if args.show:
        if args.file:
            raise UsageError("give either FILE.csv (upload) or --show (read back), not both")
        with connect(args) as rig:
            info = rig.read_table()
            phase = float(rig.get("table.phase_deg"))
            mode = str(rig.get("mode"))
        text = (
            f"table on the device: {info.points} points, CRC {info.crc:04X}, "
            f"table.phase_deg {phase:g}, mode {mode}\n" + _rows_text(info)
        )
        text += f"\nwrote {plot_table(info, Path(args.plot or 'table.png'), phase)}"
        emit(args, _info_dict(info, phase) | {"mode": mode}, text)
        return EXIT_OK
    if not args.file:
        raise UsageError("usage: meeso table FILE.csv [--phase DEG], or meeso table --show")
    try:
        got = load_table(args.file, args.points)
    except TableError as exc:
        raise UsageError(str(exc)) from exc
    if got.warning:
        print(got.warning, file=sys.stderr)
    with connect(args) as rig:
        info = rig.upload_table(got.table_mv)
        reply = rig.table_law(args.phase)
    phase = float(reply.values.get("phase_deg", "nan"))
    text = (
        f"uploaded {info.points} points (CRC {info.crc:04X}, read back equal, resampling changed "
        f"the law by {got.max_change_mv:.1f} mV at most); TABLE law on, phase {phase:g} deg"
    )
    if args.plot:
        text += f"\nwrote {plot_table(info, Path(args.plot), phase)}"
    emit(args, _info_dict(info, phase) | {"max_change_mv": got.max_change_mv}, text)
    return EXIT_OK


def add_parsers(sub: argparse._SubParsersAction[Any], common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "table",
        parents=[common],
        help="TABLE law: upload V(theta) from a CSV and switch to it, or --show the device's",
        description="FILE.csv has rows angle_deg,volts (a header row is allowed), any number, "
        "each within ±3 V; the law through them (linear, wrapping) is resampled to 64 points "
        "(or the file's own if it gives P <= 64 uniform rows from 0 deg), with a warning when "
        "that changes it by more than 10 mV. The upload is checked by CRC and read back.",
    )
    p.add_argument("file", nargs="?", metavar="FILE.csv")
    p.add_argument("--phase", type=float, metavar="DEG", help="table.phase_deg, -360..360")
    p.add_argument("--points", type=int, metavar="P", help="resample to P points (1..64)")
    p.add_argument("--show", action="store_true", help="print the table the device holds")
    p.add_argument(
        "--plot",
        metavar="PNG",
        help="plot the device's table to this PNG (--show: default table.png)",
    )
    p.set_defaults(func=cmd_table)
