"""`python -m meeso_sim.results_3d --out DIR`: every 3D number of docs/simulation.md §8.

One command, fixed seeds: the DC sweep (medium paper, ideal controller, the calibration
targets), the IPMC-off step in the rig medium, the sine and square laws at four phases
(medium paper, predictions), and Table 1 with the firmware in the loop (medium rig, the
DELAY law a prediction). Writes DIR/<part>/results.json (or table1.json) and the figures,
and DIR/summary.txt with the lines docs/simulation.md quotes.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from .experiments import sweep, table1


def _pct(rows: list[dict[str, Any]], ref: float) -> list[str]:
    out = []
    for r in rows:
        m = r["speed_x0_mm_s"]["mean"]
        ci = r["speed_x0_mm_s"]["ci95"]
        out.append(
            f"  {r['scheme']:6s} {r['value_v']:+g} V phase {r['phase_deg']}: "
            f"{m:.2f} ± {ci:.2f} mm/s ({100 * (m / ref - 1):+.0f} % vs 0 V); "
            f"to 60 mm {r['time_to_mm']['60']['mean']} s (n={r['time_to_mm']['60']['n']})"
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--parts", default="dc,rig,square,sine,table1")
    ap.add_argument("--table1-trials", type=int, default=None, help="default: --trials")
    args = ap.parse_args(argv)
    parts = args.parts.split(",")
    lines: list[str] = []

    def say(s: str) -> None:
        print(s, flush=True)
        lines.append(s)

    n = args.trials
    for part in parts:
        c0, w0 = time.process_time(), time.perf_counter()
        if part == "dc":
            res = sweep("dc", None, None, n, "ideal", args.out / "dc", False, model="3d")
            ref = next(r for r in res["scenarios"] if r["value_v"] == 0.0)
            say(f"DC sweep, medium paper, ideal, {n} trials:")
            lines_ = _pct(res["scenarios"], ref["speed_x0_mm_s"]["mean"])
            for s in lines_:
                say(s)
        elif part == "rig":
            # the step at x = 0 needs only the first turns after x = 0
            res = sweep(
                "dc",
                [0.0],
                None,
                n,
                "ideal",
                args.out / "rig",
                False,
                model="3d",
                medium="rig",
                duration_s=12.0,
            )
            say(f"medium rig, ideal, {n} trials (0 V = the IPMC-off step):")
            ref = res["scenarios"][0]["speed_x0_mm_s"]["mean"]
            for s in _pct(res["scenarios"], ref):
                say(s)
        elif part in ("square", "sine"):
            res = sweep(part, None, None, n, "ideal", args.out / part, False, model="3d")
            ref = res["scenarios"][0]["speed_x0_mm_s"]["mean"]
            say(f"{part} law (3 V), medium paper, ideal, {n} trials:")
            for s in _pct(res["scenarios"], ref):
                say(s)
        elif part == "table1":
            nt = args.table1_trials or n
            tab = table1(nt, args.out / "table1", False, model="3d", medium="rig")
            say(tab.format())
        else:
            raise SystemExit(f"unknown part {part!r}")
        say(
            f"  [{part}: {time.perf_counter() - w0:.0f} s wall, "
            f"{time.process_time() - c0:.0f} s CPU]"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "summary.txt").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
