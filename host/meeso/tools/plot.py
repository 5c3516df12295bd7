"""`meeso plot FILE.csv`: a PNG of a telemetry log against device time."""

from __future__ import annotations

from pathlib import Path

from ..errors import UsageError
from .csvlog import read_log


def plot_log(csv_path: Path, png_path: Path | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")  # files only; no display needed
    import matplotlib.pyplot as plt

    if not csv_path.is_file():
        raise UsageError(f"{csv_path} does not exist")
    meta, cols = read_log(csv_path)
    if not cols.get("tick"):
        raise UsageError(f"{csv_path} holds no telemetry rows")
    out = png_path or csv_path.with_suffix(".png")
    t0 = cols["tick"][0]
    t_s = [(t - t0) / 1000.0 for t in cols["tick"]]  # ticks are ms since boot

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9, 7), constrained_layout=True)
    ax_b, ax_th, ax_v = axes
    ax_b.plot(t_s, cols["bx_ut"], label="bx_ut", lw=0.8)
    ax_b.plot(t_s, cols["by_ut"], label="by_ut", lw=0.8)
    ax_b.set_ylabel("field (uT)")
    ax_b.legend(loc="upper right")
    ax_th.plot(t_s, cols["theta_rad"], lw=0.8, color="C2")
    ax_th.set_ylabel("theta_rad")
    ax_v.plot(t_s, cols["v_cmd_v"], label="v_cmd_v", lw=0.8)
    if "v_out_v" in cols:
        ax_v.plot(t_s, cols["v_out_v"], label="v_out_v", lw=0.8, ls="--")
    ax_v.set_ylabel("volts")
    ax_v.set_xlabel("device time since first frame (s)")
    ax_v.legend(loc="upper right")
    title = f"{csv_path.name}  fw={meta.get('fw', '?')} boot={meta.get('boot', '?')}"
    title += f"  rate={meta.get('rate_hz', '?')} Hz"
    fig.suptitle(title, fontsize=9)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
