"""`python -m meeso_sim.doc_figures --out docs/img`: regenerate the figures of
docs/simulation.md (calibration scan, Fig. 4-style sweeps, the DELAY-law phase check).

The DELAY check needs the native firmware (`make native`); the rest uses the ideal controller.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

import numpy as np

from . import calibration_scan
from .controllers import LawSpec, run_firmware
from .experiments import sweep
from .magnet import FrequencySchedule
from .sensor import SensorGeometry, default_calibration


def plot_delay_check(path: Path, seed: int = 11) -> Path:
    """Firmware DELAY law (k = 250) at 1 Hz against Eq. 11 with phi = 3π/2 on true time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    geo = SensorGeometry()
    sched = FrequencySchedule(1.0)
    t = np.arange(0.0, 3.0, 0.001)
    tr = run_firmware(
        LawSpec("delay"), t, lambda tt: geo.field_ut(sched.angle_rad(tt))[None], [seed]
    )
    eq11 = 1.5 * (np.where(np.sin(2 * np.pi * t + 1.5 * np.pi) >= 0, 1.0, -1.0) + 1.0)
    by = geo.field_ut(sched.angle_rad(t))[:, 1] - default_calibration(geo).offset_y_ut
    from meeso.notebook_figures import legend_outside, save

    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(8.4, 5.4), sharex=True, layout="constrained")
    a1.plot(t, by, "k", lw=1, label="chip Y − its midpoint")
    a1.axhline(0, color="0.6", lw=0.8)
    a1.set_ylabel("field (µT)")
    a2.plot(t, eq11, color="tab:orange", lw=3, alpha=0.6, label="Eq. 11, φ = 3π/2 (true time)")
    a2.plot(t, tr.v_act_v[0], "k", lw=1, label="firmware DELAY law, k = 250 (v_act)")
    a2.set_ylabel("V_act (V)")
    a3.plot(t, tr.v_act_v[0] - eq11, color="tab:red", lw=1, label="firmware − Eq. 11")
    a3.set_ylabel("residual (V)")
    a3.set_xlabel("t (s)")
    for ax in (a1, a2, a3):
        ax.grid(alpha=0.3)
        legend_outside(ax, fontsize=7)
    fig.suptitle(
        "DELAY law (samples=250, amplitude 3 V) at 1 Hz against Eq. 11 with φ = 3π/2", fontsize=9
    )
    save(fig, path, dpi=100)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("docs/img"))
    ap.add_argument("--trials", type=int, default=30)
    args = ap.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    calibration_scan.main(["--out", str(out), "--trials", "12"])
    with tempfile.TemporaryDirectory(prefix="meeso-doc-figs-") as tmp:
        for scheme in ("dc", "sine", "square"):
            sweep(scheme, None, None, args.trials, "ideal", Path(tmp), progress=True)
            shutil.copy(Path(tmp) / f"fig4_{scheme}.png", out / f"fig4_{scheme}.png")
    plot_delay_check(out / "delay_law_check.png")
    print(f"figures written to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
