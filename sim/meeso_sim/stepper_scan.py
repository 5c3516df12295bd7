"""`python -m meeso_sim.stepper_scan`: the coupled stepper's calibration scan and its numerics.

The reduced model's own free parameters with the coupled stepper, the S mode's share of the
cubic (body.strip_s_cubic_share) and the pitch damping (foot.pitch_damping_n_m_s), are chosen
on the constant-voltage sweep only (docs/simulation.md §3): each row is the DC sweep at
-3..+3 V (30 trials on the sweep's seeds, medium paper, ideal controller, 20 s: the speed at
x = 0 needs the first 3 s after x = 0) against the 3D model's 30-trial sweep on the same
seeds. Then the numerics of the chosen set: the step halved, and the friction solve run to
convergence.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import time

import numpy as np

from .batch import run_batch
from .controllers import LawSpec
from .executor import trial_seeds_for
from .metrics import speed_at_x0
from .params import DEFAULT, SimParams

VOLTS = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
# the 3D model's DC effects (%, vs its 0 V) on the sweep's 30 trial seeds, medium paper, ideal
# controller: `python -m meeso_sim.results_3d`, docs/simulation.md §8.5 and §9
REF_3D_PCT = (-72.0, -46.0, -20.0, 0.0, 11.0, 19.0, 22.0)
SHARES = (0.0, 0.6, 0.8, 0.9)
DAMPINGS = (1e-6, 2e-6, 4e-6)


def dc_effects(
    p: SimParams, trials: int = 30, duration_s: float = 20.0
) -> tuple[float, list[float]]:
    """(0 V speed at x = 0 in mm/s, the effects in % of it at VOLTS)."""
    laws = [LawSpec("dc", dc_voltage_v=v) for v in VOLTS]
    res = run_batch(
        laws,
        trials,
        "ideal",
        params=p,
        duration_s=duration_s,
        stop_x_mm=None,
        medium="paper",
        trial_seeds=trial_seeds_for(1, trials),
    )
    g = res.gait
    speeds = [float(np.nanmean(speed_at_x0(g.t_s, g.x_mm[s]))) for s in res.slices]
    base = speeds[VOLTS.index(0.0)]
    return base, [100.0 * (s - base) / base for s in speeds]


def with_(p: SimParams, share: float, damping: float, base_radius_m: float) -> SimParams:
    return dc.replace(
        p,
        body=dc.replace(p.body, strip_s_cubic_share=share),
        foot=dc.replace(p.foot, pitch_damping_n_m_s=damping, base_radius_m=base_radius_m),
    )


def row(label: str, p: SimParams, trials: int) -> str:
    base, eff = dc_effects(p, trials)
    diff = [e - r for e, r in zip(eff, REF_3D_PCT, strict=True)]
    cells = " | ".join(f"{e:+.0f}" for i, e in enumerate(eff) if VOLTS[i] != 0.0)
    worst = max(abs(d) for d in diff)
    ssq = sum(d * d for d in diff)
    return f"| {label} | {cells} | {base:.2f} | {worst:.0f} | {ssq:.0f} |"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--quick", action="store_true", help="the chosen set and its numerics only")
    args = ap.parse_args(argv)
    p0 = DEFAULT
    chosen = (p0.body.strip_s_cubic_share, p0.foot.pitch_damping_n_m_s, p0.foot.base_radius_m)
    print(
        "| S share of the cubic, pitch damping (N·m·s), base radius (mm) | −3 V | −2 V | −1 V "
        "| +1 V | +2 V | +3 V | 0 V (mm/s) | worst pp vs 3D | sum of squares (pp²) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    grid = (
        [chosen]
        if args.quick
        else [(f, c, 0.0) for f in SHARES for c in DAMPINGS] + [(chosen[0], chosen[1], 0.4e-3)]
    )
    for f, c, rho in grid:
        mark = " (chosen)" if (f, c, rho) == chosen else ""
        print(
            row(f"{f:g}, {c:g}, {rho * 1e3:g}{mark}", with_(p0, f, c, rho), args.trials), flush=True
        )
    print(
        row(
            f"chosen, step {p0.dt_gait_s * 500:g} ms (halved)",
            dc.replace(p0, dt_gait_s=p0.dt_gait_s / 2),
            args.trials,
        ),
        flush=True,
    )
    t0 = time.perf_counter()
    print(
        row("chosen, 30 friction sweeps a step", dc.replace(p0, friction_sweeps=30), args.trials),
        flush=True,
    )
    print(f"(the last row took {time.perf_counter() - t0:.1f} s)")
    print(f"3D model, same seeds: {' / '.join(f'{r:+.0f}' for r in REF_3D_PCT if r)} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
