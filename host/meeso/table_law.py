"""The TABLE law, V = table(theta + phase): its meaning, and tables from CSV files.

One definition for the firmware, the host and the simulator (docs/protocol.md, "table"):

- the table holds P points (1 <= P <= TABLE_POINTS_MAX), point i standing for the angle
  360·i/P degrees of theta + phase (one magnet revolution);
- between points the voltage is linear in the angle, and it wraps: past point P-1 it runs
  towards point 0;
- values are integer millivolts within ±3000 mV (the IPMC's ±3 V limit); 1 mV is below one
  DAC code at the stage output (6 V / 4095 = 1.47 mV).

A CSV law (rows angle_deg, volts, any number, any order) means the periodic piecewise-linear
function through its rows; it is resampled onto P uniform points, and `Resampled.max_change_mv`
says how far the resampled law is from the CSV's (the largest gap of two piecewise-linear
functions sits at a breakpoint of one of them, so checking both sets of points is exact).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from . import contract

Array = npt.NDArray[np.float64]

TABLE_POINTS_MAX = contract.TABLE_MAX_POINTS  # firmware capacity (the contract)
TABLE_PUT_MAX = 12  # values per `table put` line (a request has at most 16 tokens, 120 bytes)
TABLE_LIMIT_MV = contract.TABLE_LIMIT_MV  # the IPMC never sees more than ±3 V (docs/safety.md)
RESAMPLE_WARN_MV = 10.0  # `meeso table` warns beyond this change


class TableError(ValueError):
    """A table or CSV law that cannot be used as it is (the message says why and where)."""


def check_table_mv(table_mv: Sequence[int]) -> tuple[int, ...]:
    """The table as a tuple of ints, or TableError (size, integer values, ±3000 mV)."""
    vals = tuple(table_mv)
    if not 1 <= len(vals) <= TABLE_POINTS_MAX:
        raise TableError(f"a table holds 1 to {TABLE_POINTS_MAX} points, not {len(vals)}")
    out = []
    for i, v in enumerate(vals):
        if isinstance(v, float) and not float(v).is_integer():
            raise TableError(f"point {i}: {v} is not a whole number of millivolts")
        iv = int(v)
        if abs(iv) > TABLE_LIMIT_MV:
            raise TableError(f"point {i}: {iv} mV is beyond the ±{TABLE_LIMIT_MV} mV limit")
        out.append(iv)
    return tuple(out)


def table_crc(table_mv: Sequence[int]) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, the protocol's line CRC) over the
    point count as one byte, then each point as int16 little-endian: what `status` and `id`
    report as table_crc."""
    import binascii
    import struct

    t = check_table_mv(table_mv)
    return binascii.crc_hqx(struct.pack(f"<B{len(t)}h", len(t), *t), 0xFFFF)


def upload_commands(table_mv: Sequence[int]) -> list[str]:
    """The protocol lines that upload a table (docs/protocol.md): begin, puts, commit."""
    t = check_table_mv(table_mv)
    lines = [f"table begin {len(t)}"]
    for i in range(0, len(t), TABLE_PUT_MAX):
        chunk = " ".join(str(v) for v in t[i : i + TABLE_PUT_MAX])
        lines.append(f"table put {i} {chunk}")
    lines.append(f"table commit {table_crc(t):04X}")
    return lines


def table_volts(table_mv: Sequence[int], angle_rad: npt.ArrayLike, phase_deg: float) -> Array:
    """V (volts) of the table law at angle theta = angle_rad (any shape), phase in degrees."""
    t = np.asarray(check_table_mv(table_mv), dtype=float)
    p = len(t)
    turns = (np.asarray(angle_rad, dtype=float) + math.radians(phase_deg)) / (2 * math.pi)
    u = np.mod(turns, 1.0) * p
    i = np.minimum(np.floor(u).astype(np.int64), p - 1)  # mod can round up to exactly 1.0
    f = u - i
    a = t[i]
    b = t[(i + 1) % p]
    return (a + (b - a) * f) * 1e-3


def grid_deg(points: int) -> Array:
    """The angles (deg) of the table's points."""
    return np.arange(points, dtype=float) * (360.0 / points)


# ------------------------------------------------------------------- CSV laws --
@dataclass(frozen=True)
class CsvLaw:
    """A law as written in a CSV file: rows sorted by angle in [0, 360)."""

    angle_deg: Array
    volts: Array
    source: str = ""

    def volts_at(self, angle_deg: npt.ArrayLike) -> Array:
        """The periodic piecewise-linear law through the rows."""
        a = np.mod(np.asarray(angle_deg, dtype=float), 360.0)
        if len(self.angle_deg) == 1:
            return np.full_like(a, self.volts[0])
        return np.interp(a, self.angle_deg, self.volts, period=360.0)

    def uniform_points(self) -> int | None:
        """P if the rows are exactly P <= 64 uniform points starting at 0 deg, else None."""
        p = len(self.angle_deg)
        if p > TABLE_POINTS_MAX:
            return None
        return p if np.allclose(self.angle_deg, grid_deg(p), atol=1e-6, rtol=0) else None


@dataclass(frozen=True)
class Resampled:
    table_mv: tuple[int, ...]
    max_change_mv: float  # largest |resampled law - CSV law| over every angle

    @property
    def warning(self) -> str | None:
        if self.max_change_mv <= RESAMPLE_WARN_MV:
            return None
        return (
            f"warning: resampling to {len(self.table_mv)} points changes the law by up to "
            f"{self.max_change_mv:.0f} mV (more than {RESAMPLE_WARN_MV:.0f} mV); "
            f"give the law as {TABLE_POINTS_MAX} rows at multiples of "
            f"{360 / TABLE_POINTS_MAX:g} deg to upload it unchanged"
        )


def parse_csv_law(text: str, source: str = "table") -> CsvLaw:
    """Rows `angle_deg,volts` (a header row naming them is allowed; `#` lines are comments)."""
    angles: list[float] = []
    volts: list[float] = []
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    for n, row in enumerate(csv.reader(lines), start=1):
        cells = [c.strip() for c in row]
        if n == 1 and cells and not _is_number(cells[0]):
            if [c.lower() for c in cells[:2]] != ["angle_deg", "volts"]:
                raise TableError(f"{source}: the header must be angle_deg,volts, not {row}")
            continue
        if len(cells) < 2:
            raise TableError(f"{source}, row {n}: need two columns angle_deg,volts, got {row}")
        try:
            a, v = float(cells[0]), float(cells[1])
        except ValueError:
            raise TableError(f"{source}, row {n}: {row} are not two numbers") from None
        if not (math.isfinite(a) and math.isfinite(v)):
            raise TableError(f"{source}, row {n}: {row} is not finite")
        if abs(v) > TABLE_LIMIT_MV / 1000.0:
            raise TableError(f"{source}, row {n}: {v:g} V is beyond the ±3 V limit")
        angles.append(a % 360.0)
        volts.append(v)
    if not angles:
        raise TableError(f"{source}: no rows (expected angle_deg,volts)")
    order = np.argsort(angles, kind="stable")
    ang = np.asarray(angles)[order]
    if np.any(np.diff(ang) < 1e-9):
        dup = ang[1:][np.diff(ang) < 1e-9][0]
        raise TableError(f"{source}: two rows at {dup:g} deg (angles are taken modulo 360)")
    return CsvLaw(angle_deg=ang, volts=np.asarray(volts)[order], source=source)


def load_csv_law(path: Path | str) -> CsvLaw:
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise TableError(f"cannot read table file {p}: {exc.strerror or exc}") from exc
    return parse_csv_law(text, source=str(p))


def resample(law: CsvLaw, points: int | None = None) -> Resampled:
    """The law on `points` uniform points (default: the CSV's own if uniform, else 64)."""
    p = points if points is not None else (law.uniform_points() or TABLE_POINTS_MAX)
    if not 1 <= p <= TABLE_POINTS_MAX:
        raise TableError(f"a table holds 1 to {TABLE_POINTS_MAX} points, not {p}")
    grid = grid_deg(p)
    table = tuple(int(v) for v in np.rint(law.volts_at(grid) * 1000.0))
    table = check_table_mv(table)
    both = np.concatenate([grid, law.angle_deg])
    got = table_volts(table, np.deg2rad(both), 0.0)
    change = float(np.max(np.abs(got - law.volts_at(both)))) * 1000.0
    return Resampled(table_mv=table, max_change_mv=change)


def load_table(path: Path | str, points: int | None = None) -> Resampled:
    """CSV file -> table (mV) and how much resampling changed it."""
    return resample(load_csv_law(path), points)


def write_table_csv(path: Path | str, table_mv: Sequence[int]) -> Path:
    """The table as `angle_deg,volts` rows, one per point (loads back unchanged)."""
    t = check_table_mv(table_mv)
    rows = [f"{a:.6g},{v / 1000:.3f}" for a, v in zip(grid_deg(len(t)), t, strict=True)]
    out = Path(path)
    out.write_text("angle_deg,volts\n" + "\n".join(rows) + "\n")
    return out


def square_table_mv(
    amplitude_v: float, phase_deg: float, duty: float = 0.5, points: int = TABLE_POINTS_MAX
) -> tuple[int, ...]:
    """A table for the square law A·[frac((theta + phase)/2π) < duty] at `phase_deg` = 0:
    point i is the square law at its angle. (With linear interpolation its edges are one
    point wide; the table's own phase argument is then 0.)"""
    th = np.deg2rad(grid_deg(points))
    frac = np.mod((th + math.radians(phase_deg)) / (2 * math.pi), 1.0)
    v = np.where(frac < duty - 1e-12, amplitude_v, 0.0)
    return check_table_mv(tuple(int(x) for x in np.rint(v * 1000.0)))


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
