"""`python -m meeso_sim.strip_check`: what the IPMC strip does in the two models.

The checks behind the cross-check's last disagreement (docs/simulation.md §8.6, §9):

1. *The strip's shape under tension.* The feet repel each other (antiparallel coaxial
   dipoles, ≈ 0.05 N at their flat spacing), so the strip between them is in tension. A
   linear beam under an axial tension T, with its end slopes prescribed and its ends on the
   chord, bends less in its middle and more near its ends than the free arc or cubic; its
   bending energy and its chord's shortening per squared end slope are printed in the
   reduced model's conventions for the continuous strip and for the 3D model's chain of N
   rigid segments (end segments fixed to the clamps, N - 1 hinges of (N - 1)EI/L).
2. *At the 3D model's own states* (0 V and +3 V, a few trials, t = 2 s to the end): the
   trough's vertical reaction on each foot in both models, and the foot separation the
   reduced model's kinematics give for the 3D model's foot pitches against the 3D's own.
3. *The 3D model's segment count*: the speed at x = 0 with N = 15 (shipped) and finer
   strips, paired trials, and how many trials MuJoCo had to reset.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import time

import numpy as np
import numpy.typing as npt

from .actuator_chain import ActuatorChain
from .batch import draw_seeded_trials, run_batch
from .controllers import LawSpec
from .executor import trial_seeds_for
from .gait import GaitModel
from .magnet import FrequencySchedule
from .metrics import speed_at_x0
from .params import DEFAULT, SimParams

Array = npt.NDArray[np.float64]
MU0_OVER_4PI = 1e-7  # [S] the magnetic constant over 4π, T·m/A
SECTOR_DEG = 30


def _coefficients(slope: Array, s: Array, ei_over_l: float, bend: float) -> tuple[float, float]:
    """(k, q) of one mode in the reduced model's conventions, from its slope profile over
    s ∈ [0, 1] (unit end slope) and its bending energy in units of EI/L:
    E_b = (EI/L) k (2·slope)², L - chord = L q (2·slope)² / 6."""
    short = 0.5 * float(np.sum(0.5 * (slope[1:] ** 2 + slope[:-1] ** 2) * np.diff(s)))
    return bend / (4.0 * ei_over_l), short * 6.0 / 4.0


def strip_coefficients(x: float, segments: int | None = None) -> tuple[float, float, float, float]:
    """(k_arch, q_arch, k_s, q_s) of a strip under the tension parameter x = L·sqrt(T/EI):
    the shape that minimises bending energy + T·shortening for unit end slopes (arch: +1 and
    -1; S: +1 and +1, the ends on the chord). segments=None: the continuous strip (x = 0:
    the arc and the cubic, 0.5 / 0.25 / 1.5 / 0.15); an int: the 3D model's chain."""
    out: list[float] = []
    if segments is None:
        s = np.linspace(0.0, 1.0, 20001)
        u = s - 0.5
        for mode in ("arch", "s"):
            if x < 1e-3:
                th = -2.0 * u if mode == "arch" else 6.0 * u**2 - 0.5
            elif mode == "arch":
                th = -np.sinh(x * u) / np.sinh(x / 2.0)
            else:  # theta'' = x² theta + const, mean zero (ends on the chord)
                c0 = (2.0 / x) * np.sinh(x / 2.0)
                th = (np.cosh(x * u) - c0) / (np.cosh(x / 2.0) - c0)
            d = np.gradient(th, s)
            bend = 0.5 * float(np.sum(0.5 * (d[1:] ** 2 + d[:-1] ** 2) * np.diff(s)))
            out += _coefficients(th, s, 1.0, bend)
        return out[0], out[1], out[2], out[3]
    if segments < 3:
        raise ValueError("the chain needs at least 3 segments (an interior one)")
    n = segments
    seg = 1.0 / n  # units: L = 1, EI = 1, T = x²
    kh = n - 1.0
    m = n - 2  # the interior segments' angles, and a multiplier for sum(angles) = 0
    a = np.zeros((m + 1, m + 1))
    a[:m, :m] += np.diag(np.full(m, 2.0 * kh + x * x * seg))
    a[:m, :m] -= kh * (np.eye(m, k=1) + np.eye(m, k=-1))
    a[:m, m] = a[m, :m] = 1.0
    for b1, b2 in ((1.0, -1.0), (1.0, 1.0)):
        r = np.zeros(m + 1)
        r[0] += kh * b1
        r[m - 1] += kh * b2
        r[m] = -(b1 + b2)
        phi = np.concatenate([[b1], np.linalg.solve(a, r)[:m], [b2]])
        bend = 0.5 * kh * float(np.sum(np.diff(phi) ** 2))
        short = 0.5 * seg * float(np.sum(phi**2))
        out += [bend / 4.0, short * 6.0 / 4.0]
    return out[0], out[1], out[2], out[3]


def feet_repulsion_n(p: SimParams = DEFAULT) -> tuple[float, float]:
    """(the feet's flat spacing D0 in m, their repulsion there in N): antiparallel coaxial
    dipoles, F = 6 (mu0/4pi) m² / D0⁴."""
    geo = GaitModel(p).geo
    d0 = float(geo.shape(np.zeros(1), np.zeros(1)).dx[0])
    return d0, 6.0 * MU0_OVER_4PI * p.foot.moment_am2**2 / d0**4


def tension_parameter(p: SimParams = DEFAULT) -> float:
    """x = L·sqrt(T/EI) with T the feet's repulsion at their flat spacing."""
    _, t = feet_repulsion_n(p)
    return p.body.length_m * float(np.sqrt(t / p.body.ei_n_m2))


def coefficient_table(p: SimParams = DEFAULT) -> str:
    x = tension_parameter(p)
    geo = GaitModel(p).geo
    rows = [
        ("continuous, no tension (the arc and the cubic)", strip_coefficients(0.0)),
        (f"continuous, tension x = {x:.2f}", strip_coefficients(x)),
    ]
    n = p.model3d.n_segments
    rows += [
        (f"3D chain, N = {n}, no tension", strip_coefficients(0.0, n)),
        (f"3D chain, N = {n}, tension x = {x:.2f}", strip_coefficients(x, n)),
        (f"3D chain, N = {2 * n}, tension x = {x:.2f}", strip_coefficients(x, 2 * n)),
    ]
    lines = [
        "| strip | k_arch | q_arch | k_s | q_s |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {name} | " + " | ".join(f"{c:.3f}" for c in cs) + " |" for name, cs in rows]
    lines.append(
        f"| reduced model as shipped ({p.body.strip_shape}) | {geo.k_arch:.3f} | "
        f"{geo.q_arch:.3f} | {geo.k_s:.3f} | {geo.q_s:.3f} |"
    )
    return "\n".join(lines)


def _dc_moment_n_m(p: SimParams, volts: float) -> float:
    chain = ActuatorChain(p.stage, p.ipmc, p.body, p.tick_s)
    return float(chain.moment_n_m(np.full((1, 3000), volts))[0, -1])


def states_table(trials: int, seconds: float, p: SimParams = DEFAULT) -> str:
    """Per 30° of the turn (t >= 2 s): the vertical reactions, both models (mN), and the
    foot separation at the 3D's pitches, 3D minus the reduced kinematics (µm)."""
    from .mujoco_sim import Mujoco3dModel  # here: the reduced path never imports mujoco

    seeds = trial_seeds_for(1, trials)
    base, start, scatter = draw_seeded_trials(seeds, p)
    geo = GaitModel(p).geo
    sched = FrequencySchedule(1.0)
    model3d = Mujoco3dModel(p, medium="paper")
    dt = p.model3d.dt_s
    t: Array = np.arange(round(seconds / dt), dtype=np.float64) * dt
    angle = sched.angle_rad(t)[None, :] + base.phase_rad[:, None]
    lines = [
        "| V | turn (°) | N rear, 3D / reduced (mN) | N front, 3D / reduced (mN) "
        "| separation, 3D − reduced kinematics (µm) |",
        "|---|---|---|---|---|",
    ]
    for volts in (0.0, 3.0):
        moment = np.full_like(angle, _dc_moment_n_m(p, volts))
        r3 = model3d.run(
            t,
            angle,
            moment,
            base,
            start,
            np.random.default_rng(seeds[0]),
            friction_scatter=scatter,
            contact_forces=True,
        )
        red = run_batch(
            [LawSpec("dc", dc_voltage_v=volts)],
            trials,
            "ideal",
            params=p,
            duration_s=seconds,
            stop_x_mm=None,
            medium="paper",
            trial_seeds=seeds,
        ).gait
        sep = np.full_like(r3.x_rear_mm, np.nan)
        ok = np.isfinite(r3.pitch_rear_rad)
        sep[ok] = (r3.x_front_mm - r3.x_rear_mm)[ok] * 1e3 - 1e6 * geo.shape(
            r3.pitch_rear_rad[ok], r3.pitch_front_rad[ok]
        ).dx
        for lo in range(0, 360, SECTOR_DEG):

            def sector(ts: Array, lo: int = lo) -> npt.NDArray[np.bool_]:
                turn = (ts % 1.0) * 360.0
                return (ts >= 2.0) & (turn >= lo) & (turn < lo + SECTOR_DEG)

            s3, sr = sector(r3.t_s), sector(red.t_s)
            med = [
                float(np.nanmedian(a[:, m]))
                for a, m in (
                    (r3.n_rear_n, s3),
                    (red.n_rear_n, sr),
                    (r3.n_front_n, s3),
                    (red.n_front_n, sr),
                )
            ]
            gap = float(np.nanmedian(sep[:, s3]))
            lines.append(
                f"| {volts:+g} | {lo}–{lo + SECTOR_DEG} | {1e3 * med[0]:.1f} / {1e3 * med[1]:.1f} "
                f"| {1e3 * med[2]:.1f} / {1e3 * med[3]:.1f} | {gap:+.0f} |"
            )
    return "\n".join(lines)


SEGMENT_LAWS = (
    ("dc −3 V", LawSpec("dc", dc_voltage_v=-3.0)),
    ("dc 0 V", LawSpec("dc", dc_voltage_v=0.0)),
    ("dc +3 V", LawSpec("dc", dc_voltage_v=3.0)),
    ("square 0", LawSpec("square", amplitude_v=3.0, phase_deg=0.0)),
    ("square 3π/2", LawSpec("square", amplitude_v=3.0, phase_deg=270.0)),
)


def segments_table(
    trials: int, counts: tuple[int, ...], seconds: float, p: SimParams = DEFAULT
) -> str:
    """The speed at x = 0 (mean over the trials MuJoCo did not reset, how many) per segment
    count; the same trial seeds at every count."""
    lines = [
        "| N | " + " | ".join(name for name, _ in SEGMENT_LAWS) + " | trials reset | CPU s |",
        "|---" * (len(SEGMENT_LAWS) + 3) + "|",
    ]
    for n in counts:
        pn = dc.replace(p, model3d=dc.replace(p.model3d, n_segments=n))
        c0 = time.process_time()
        res = run_batch(
            [law for _, law in SEGMENT_LAWS],
            trials,
            "ideal",
            params=pn,
            duration_s=seconds,
            stop_x_mm=None,
            model="3d",
            medium="paper",
            trial_seeds=trial_seeds_for(1, trials),
        )
        cells = []
        for sl in res.slices:
            v = speed_at_x0(res.gait.t_s, res.gait.x_mm[sl])
            ok = np.isfinite(v)
            cells.append(f"{np.mean(v[ok]):.2f} ({ok.sum()})" if ok.any() else "— (0)")
        reset = int(np.sum(getattr(res.gait, "unstable", 0)))
        lines.append(
            f"| {n} | "
            + " | ".join(cells)
            + f" | {reset} of {trials * len(SEGMENT_LAWS)} | {time.process_time() - c0:.0f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--state-trials", type=int, default=4)
    ap.add_argument("--state-seconds", type=float, default=6.0)
    ap.add_argument("--segment-trials", type=int, default=30)
    ap.add_argument("--segments", default="15,20,30", help="comma-separated segment counts")
    ap.add_argument("--segment-seconds", type=float, default=10.0)
    ap.add_argument("--skip", default="", help="comma list of: states,segments")
    args = ap.parse_args(argv)
    skip = set(filter(None, args.skip.split(",")))
    d0, t0 = feet_repulsion_n()
    print(
        f"feet's flat spacing {1e3 * d0:.1f} mm, repulsion {1e3 * t0:.1f} mN, "
        f"tension parameter x = L·sqrt(T/EI) = {tension_parameter():.2f}"
    )
    print(coefficient_table())
    if "states" not in skip:
        print()
        print(states_table(args.state_trials, args.state_seconds))
    if "segments" not in skip:
        print()
        counts = tuple(int(c) for c in args.segments.split(","))
        print(segments_table(args.segment_trials, counts, args.segment_seconds))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
