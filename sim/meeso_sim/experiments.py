"""The paper's experiments: voltage/phase sweeps (its Fig. 4) and Table 1 (firmware in the loop).

Front-ends: `meeso sim sweep ...` and `meeso sim table1 ...` (host CLI) call sweep() / table1().
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .batch import CONTROLLERS
from .controllers import LawSpec
from .executor import Executor, run_trials, trial_seeds_for
from .metrics import anova_p, crossing_times, mean_ci95, speed_at_x0, speed_profile
from .params import DEFAULT, SimParams

SCHEMES = ("dc", "sine", "square", "delay", "off", "table")
DISTANCES_MM = (20, 40, 60)
DEFAULT_DC_V = [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]
DEFAULT_PHASES_DEG = [0.0, 90.0, 180.0, 270.0]


@dataclass(frozen=True)
class ScenarioSpec:
    scheme: str
    value_v: float
    phase_deg: float | None = None
    table_mv: tuple[int, ...] = ()  # scheme "table": the points (table_law.py)

    def law(self) -> LawSpec:
        if self.scheme == "table":
            return LawSpec("table", table_mv=self.table_mv, phase_deg=self.phase_deg or 0.0)
        if self.scheme == "off":
            return LawSpec("off")
        if self.scheme == "dc":
            return LawSpec("dc", dc_voltage_v=self.value_v)
        if self.scheme in ("sine", "square"):
            return LawSpec(self.scheme, amplitude_v=self.value_v, phase_deg=self.phase_deg or 0.0)
        if self.scheme == "delay":
            return LawSpec("delay", amplitude_v=self.value_v, delay_samples=250)
        raise ValueError(f"scheme {self.scheme!r}: use one of {', '.join(SCHEMES)}")

    @property
    def label(self) -> str:
        if self.scheme == "table":
            return f"table ({len(self.table_mv)} points), φ={self.phase_deg or 0.0:g}°"
        if self.scheme in ("sine", "square"):
            return f"{self.scheme} {self.value_v:g} V, φ={self.phase_deg:g}°"
        if self.scheme == "off":
            return "IPMC off"
        return f"{self.scheme} {self.value_v:+g} V"


def scenarios_for(
    scheme: str,
    values_v: Sequence[float] | None,
    phases_deg: Sequence[float] | None,
    table_mv: Sequence[int] | None = None,
) -> list[ScenarioSpec]:
    if scheme not in SCHEMES:
        raise ValueError(f"scheme {scheme!r}: use one of {', '.join(SCHEMES)}")
    if scheme == "table":
        if not table_mv:
            raise ValueError("scheme table needs a table (--table-file FILE.csv)")
        phs = list(phases_deg if phases_deg is not None else [0.0])
        tab = tuple(int(v) for v in table_mv)
        return [
            ScenarioSpec("dc", 0.0),
            *[ScenarioSpec("table", 0.0, float(p), table_mv=tab) for p in phs],
        ]
    if scheme == "dc":
        return [ScenarioSpec("dc", float(v)) for v in (values_v or DEFAULT_DC_V)]
    if scheme in ("sine", "square"):
        vals = list(values_v or [3.0])
        phs = list(phases_deg if phases_deg is not None else DEFAULT_PHASES_DEG)
        specs = [ScenarioSpec(scheme, float(v), float(p)) for v in vals for p in phs]
        return [ScenarioSpec("dc", 0.0), *specs]  # V = 0 is the reference (Fig. 4)
    if scheme == "delay":
        return [
            ScenarioSpec("dc", 0.0),
            *[ScenarioSpec("delay", float(v)) for v in (values_v or [3.0])],
        ]
    return [ScenarioSpec("off", 0.0)]


def _summary(spec: ScenarioSpec, t: np.ndarray, x: np.ndarray) -> dict[str, Any]:
    t0 = crossing_times(t, x, 0.0)
    centres, sp = speed_profile(t, x)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # bins no trial reached: None
        means = np.nanmean(sp, axis=0)
    prof = [float(v) if np.isfinite(v) else None for v in means]
    # the 95 % CI of each bin's mean speed, for the bands of the Fig. 4-style plots
    ci = [mean_ci95(sp[:, j])["ci95"] for j in range(sp.shape[1])]
    return {
        "scheme": spec.scheme,
        "value_v": spec.value_v,
        "phase_deg": spec.phase_deg,
        "trials": int(x.shape[0]),
        "speed_x0_mm_s": mean_ci95(speed_at_x0(t, x)),
        "speed_profile": {
            "x_mm": [float(c) for c in centres],
            "mean_mm_s": prof,
            "ci95_mm_s": [None if c is None else float(c) for c in ci],
        },
        "time_to_mm": {
            str(d): mean_ci95(crossing_times(t, x, float(d)) - t0) for d in DISTANCES_MM
        },
    }


def sweep(
    scheme: str,
    values_v: list[float] | None,
    phases_deg: list[float] | None,
    trials: int,
    controller: str,
    out_dir: Path,
    progress: bool,
    *,
    params: SimParams = DEFAULT,
    seed: int = 1,
    duration_s: float = 60.0,
    model: str = "reduced",
    medium: str | None = None,
    executor: Executor | None = None,
    chunk_trials: int | None = None,
    table_mv: Sequence[int] | None = None,
) -> dict[str, Any]:
    """Run a sweep, write out_dir/results.json and Fig. 4-style PNGs; return the results.

    model "3d" runs the MuJoCo model in `medium` ("paper" or "rig"); results.json then also
    names the model and medium (the other keys are the same for both models). Trial j has
    the seed seed·1000 + j whatever the executor (executor.py)."""
    specs = scenarios_for(scheme, values_v, phases_deg, table_mv)
    if controller not in CONTROLLERS:
        raise ValueError(f"controller {controller!r}: use one of {', '.join(CONTROLLERS)}")
    res = run_trials(
        [s.law() for s in specs],
        trial_seeds_for(seed, trials),
        controller,
        executor=executor,
        chunk_trials=chunk_trials,
        params=params,
        duration_s=duration_s,
        progress=progress,
        label=f"sweep {scheme}",
        model=model,
        medium=medium,
    )
    g = res.gait
    rows = [_summary(s, g.t_s, g.x_mm[sl]) for s, sl in zip(specs, res.slices, strict=True)]
    out = {
        "controller": controller,
        "seed": seed,
        "duration_s": float(g.t_s[-1]),
        "scenarios": rows,
    }
    if model != "reduced":
        out["model"] = model
        out["medium"] = medium or params.model3d.medium
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "results.json").write_text(json.dumps(out, indent=2))
    from .figures import plot_sweep

    plot_sweep(out, specs, out_dir / f"fig4_{scheme}.png")
    return out


# -------------------------------------------------------------------- Table 1 --
TABLE1_METHODS = (
    ("No Act.", ScenarioSpec("off", 0.0)),
    ("DC Act.", ScenarioSpec("dc", 3.0)),
    ("SQW Act.", ScenarioSpec("delay", 3.0)),
)
PAPER_TABLE1 = {  # [P Table 1] mean ± 95% CI (s)
    "No Act.": {"20": (9.4, 2.6), "40": (15.8, 3.6), "60": (21.1, 5.6)},
    "DC Act.": {"20": (3.0, 1.1), "40": (7.9, 2.1), "60": (15.1, 5.6)},
    "SQW Act.": {"20": (4.7, 3.1), "40": (10.0, 4.1), "60": (16.1, 6.7)},
}
PAPER_ANOVA_P = {"20": 8.0e-4, "40": 0.0018, "60": 0.15}


@dataclass
class Table1:
    trials: int
    times_s: dict[str, dict[str, list[float | None]]]  # method -> distance -> s (None: not reached)
    controller: str = "firmware"
    notes: list[str] = field(default_factory=list)

    def row(self, method: str, dist: str) -> dict[str, float | int | None]:
        return mean_ci95(np.array(self.times_s[method][dist], dtype=float))

    def p_value(self, dist: str) -> float | None:
        return anova_p([np.asarray(self.times_s[m][dist], float) for m, _ in TABLE1_METHODS])

    def as_dict(self) -> dict[str, Any]:
        return {
            "trials": self.trials,
            "controller": self.controller,
            "rows": {
                d: {m: self.row(m, d) for m, _ in TABLE1_METHODS} | {"anova_p": self.p_value(d)}
                for d in map(str, DISTANCES_MM)
            },
            "times_s": self.times_s,
        }

    def format(self) -> str:
        def cell(st: dict[str, float | int | None]) -> str:
            if st["mean"] is None:
                return "not reached"
            ci = "" if st["ci95"] is None else f" ± {st['ci95']:.1f}"
            miss = "" if st["n"] == self.trials else f" ({st['n']}/{self.trials})"
            return f"{st['mean']:.1f}{ci} s{miss}"

        head = ["distance", *[m for m, _ in TABLE1_METHODS], "ANOVA p"]
        lines = [
            f"Table 1 (simulated, {self.controller} in the loop, {self.trials} trials per method)",
            " | ".join(f"{h:>16}" for h in head),
        ]
        for d in map(str, DISTANCES_MM):
            p = self.p_value(d)
            cells = [cell(self.row(m, d)) for m, _ in TABLE1_METHODS]
            ptxt = "n/a" if p is None else f"{p:.2g}"
            lines.append(" | ".join(f"{c:>16}" for c in [f"{d} mm", *cells, ptxt]))
        lines.append("paper (experiment):")
        for d in map(str, DISTANCES_MM):
            cells = [
                f"{PAPER_TABLE1[m][d][0]} ± {PAPER_TABLE1[m][d][1]} s" for m, _ in TABLE1_METHODS
            ]
            lines.append(
                " | ".join(f"{c:>16}" for c in [f"{d} mm", *cells, f"{PAPER_ANOVA_P[d]:.2g}"])
            )
        lines.extend(self.notes)
        return "\n".join(lines)


def table1(
    trials: int,
    out_dir: Path,
    progress: bool,
    *,
    controller: str = "firmware",
    params: SimParams = DEFAULT,
    seed: int = 1,
    duration_s: float = 60.0,
    model: str = "reduced",
    medium: str | None = "rig",
    executor: Executor | None = None,
    chunk_trials: int | None = None,
) -> Table1:
    """No Act. / DC +3 V / SQW (DELAY law, k = 250) with the firmware in the loop; medium rig
    by default (Table 1 is the experiment's)."""
    specs = [s for _, s in TABLE1_METHODS]
    res = run_trials(
        [s.law() for s in specs],
        trial_seeds_for(seed, trials),
        controller,
        executor=executor,
        chunk_trials=chunk_trials,
        params=params,
        duration_s=duration_s,
        progress=progress,
        label="table1",
        model=model,
        medium=medium,
    )
    g = res.gait
    times: dict[str, dict[str, list[float | None]]] = {}
    for (name, _), sl in zip(TABLE1_METHODS, res.slices, strict=True):
        x = g.x_mm[sl]
        t0 = crossing_times(g.t_s, x, 0.0)
        times[name] = {
            str(d): [_finite(v) for v in crossing_times(g.t_s, x, float(d)) - t0]
            for d in DISTANCES_MM
        }
    tab = Table1(trials=trials, times_s=times, controller=controller)
    if model != "reduced":
        tab.notes.append(f"3D MuJoCo model, medium {medium or params.model3d.medium}")
    tab.notes.append(
        "times from crossing x = 0; model calibrated to the constant-voltage results (Fig. 4a) "
        "and the 2 mm/turn step, never to the square-law outcomes (docs/simulation.md)"
    )
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "table1.json").write_text(json.dumps(tab.as_dict(), indent=2, allow_nan=False))
    (out_dir / "table1.txt").write_text(tab.format() + "\n")
    return tab


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None
