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
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.4, 4.0), dpi=100, sharex=True)
    a1.plot(t, by, "k", lw=1)
    a1.axhline(0, color="0.6", lw=0.8)
    a1.set_ylabel("chip Y − midpoint (µT)")
    a2.plot(t, eq11, color="tab:orange", lw=3, alpha=0.6, label="Eq. 11, φ = 3π/2 (true time)")
    a2.plot(t, tr.v_act_v[0], "k", lw=1, label="firmware DELAY law, k = 250 (v_act_v)")
    a2.set_ylabel("V_act (V)")
    a2.set_xlabel("t (s)")
    a2.legend(fontsize=7, loc="upper right")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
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
