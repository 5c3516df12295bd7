"""`meeso plot FILE.csv`: a telemetry log (`meeso stream`) or a simulator trace
(`meeso bench run`) as a PNG for a lab notebook.

Telemetry: field, angle and volts on one device-time axis, the title naming the
mode and its parameters as the log's header recorded them. Trace: field, volts
(for the DELAY law with Eq. 11 at phi = 3pi/2 and the residual, firmware minus
Eq. 11), the magnet angle, on one time axis; the robot's position over the whole
run below it with its own labelled time axis.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from ..errors import UsageError
from .csvlog import read_log

TRACE_HEADER = "t_s,magnet_angle_rad"
MODE_KEYS = {
    "off": (),
    "dc": ("voltage_v",),
    "sine": ("amplitude_v", "phase_deg", "offset_v"),
    "square": ("amplitude_v", "phase_deg", "duty"),
    "delay": ("samples", "amplitude_v"),
}


def _kind(path: Path) -> str:
    if not path.is_file():
        raise UsageError(f"{path} does not exist")
    head = path.read_bytes()[:4096]
    try:
        text = head.decode("ascii")
    except UnicodeDecodeError:
        raise UsageError(
            f"{path} is not a text CSV (binary data); `meeso plot` reads the CSV of "
            "`meeso stream` or the trace.csv of `meeso bench run`"
        ) from None
    if text.startswith("# meeso telemetry log") or "\nhost_t_s," in text:
        return "telemetry"
    if text.startswith(TRACE_HEADER):
        return "trace"
    first = text.splitlines()[0] if text else ""
    raise UsageError(
        f"{path}: not a meeso telemetry log or simulator trace (first line {first[:60]!r}); "
        "`meeso plot` reads the CSV of `meeso stream` or the trace.csv of `meeso bench run`"
    )


def plot_file(path: Path, png_path: Path | None = None) -> Path:
    """Either kind of CSV, told apart by its first line."""
    if _kind(path) == "trace":
        return plot_trace(path, png_path)
    return plot_log(path, png_path)


def mode_summary(mode: str, values: dict[str, str]) -> str:
    """`square amplitude_v=3 phase_deg=270 duty=0.5` from parameter values by name."""
    keys = MODE_KEYS.get(mode, ())
    parts = [f"{k}={values[f'{mode}.{k}']}" for k in keys if f"{mode}.{k}" in values]
    return " ".join([mode.upper(), *parts])


def plot_log(csv_path: Path, png_path: Path | None = None) -> Path:
    from ..notebook_figures import legend_outside, new_figure, save

    if _kind(csv_path) != "telemetry":
        raise UsageError(f"{csv_path} is a simulator trace; use plot_trace (meeso plot does)")
    meta, cols = read_log(csv_path)
    if not cols.get("tick"):
        raise UsageError(f"{csv_path} holds no telemetry rows")
    out = png_path or csv_path.with_suffix(".png")
    t0 = cols["tick"][0]
    t_s = [(t - t0) / 1000.0 for t in cols["tick"]]  # ticks are ms since boot
    params = {k[len("param ") :]: v for k, v in meta.items() if k.startswith("param ")}
    mode = params.get("mode", "?")

    fig, axes = new_figure(3, sharex=True)
    ax_b, ax_th, ax_v = axes
    ax_b.plot(t_s, cols["bx_ut"], label="bx (sensor X)", lw=0.8)
    ax_b.plot(t_s, cols["by_ut"], label="by (sensor Y)", lw=0.8)
    ax_b.set_ylabel("field (µT)")
    legend_outside(ax_b)
    ax_th.plot(t_s, cols["theta_rad"], lw=0.8, color="C2", label="theta (firmware)")
    ax_th.set_ylabel("magnet angle (rad)")
    legend_outside(ax_th)
    ax_v.plot(t_s, cols["v_cmd_v"], label="v_cmd (commanded)", lw=0.8)
    if "v_out_v" in cols:
        ax_v.plot(t_s, cols["v_out_v"], label="v_out (DAC code as volts)", lw=0.8, ls="--")
    ax_v.set_ylabel("IPMC voltage (V)")
    ax_v.set_xlabel("device time since the first frame (s)")
    legend_outside(ax_v)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"{mode_summary(mode, params)}: telemetry at {meta.get('rate_hz', '?')} Hz\n"
        f"{csv_path.name}, fw {meta.get('fw', '?')} boot {meta.get('boot', '?')}, "
        f"started {meta.get('host_start', '?')}",
        fontsize=10,
    )
    save(fig, out)
    return out


def _read_trace(path: Path) -> dict[str, list[float]]:
    lines = path.read_text(encoding="ascii").splitlines()
    names = lines[0].split(",")
    cols: dict[str, list[float]] = {n: [] for n in names}
    for line in lines[1:]:
        parts = line.split(",")
        if len(parts) == len(names):
            for n, v in zip(names, parts, strict=True):
                cols[n].append(float(v))
    if not cols.get("t_s"):
        raise UsageError(f"{path} holds no trace rows")
    return cols


def _scenario_title(path: Path) -> tuple[str, dict[str, Any]]:
    scenario = path.with_name("scenario.json")
    if not scenario.is_file():
        return f"simulator trace {path.name}", {}
    sc = json.loads(scenario.read_text())
    fw = sc.get("firmware", {})
    mode = str(fw.get("mode", "?"))
    keys = {
        "dc": ("voltage_v",),
        "sine": ("amplitude_v", "phase_deg", "offset_v"),
        "square": ("amplitude_v", "phase_deg", "duty"),
        "delay": ("delay_samples", "amplitude_v"),
    }.get(mode, ())
    parts = [f"{k}={fw[k]}" for k in keys if fw.get(k) is not None]
    freq = sc.get("magnet", {}).get("frequency_hz")
    f_text = ""
    if isinstance(freq, list) and freq:
        f_text = ", magnet " + " -> ".join(f"{seg[1]:g}" for seg in freq) + " Hz"
    title = (
        f"{' '.join([mode.upper(), *parts])}{f_text}, {sc.get('controller', '?')} controller, "
        f"seed {sc.get('seed', '?')}, {sc.get('duration_s', '?')} s simulated"
    )
    return title, fw


def plot_trace(trace_csv: Path, png_path: Path | None = None, window_s: float = 3.0) -> Path:
    """A simulator trace: the law's first window_s seconds on one shared time axis
    (field, volts, for DELAY the residual against Eq. 11, angle), the robot's
    position over the whole run below."""
    from ..notebook_figures import legend_outside, new_figure, save

    cols = _read_trace(trace_csv)
    out = png_path or trace_csv.with_suffix(".png")
    title, fw = _scenario_title(trace_csv)
    t = cols["t_s"]
    duration_s = t[-1] - t[0]
    n = sum(1 for x in t if x - t[0] <= window_s) if duration_s > 2 * window_s else len(t)
    span = f"first {window_s:g} s" if n < len(t) else "whole run"
    delay = fw.get("mode") == "delay"
    rows = 5 if delay else 4
    fig, axes = new_figure(rows, width_in=10.0, row_in=1.8)
    law_axes = axes[:-1]
    for ax in law_axes[1:]:
        ax.sharex(law_axes[0])
    ax_b = law_axes[0]
    ax_b.plot(t[:n], cols["bx_ut"][:n], lw=0.8, label="bx (sensor X, true)")
    ax_b.plot(t[:n], cols["by_ut"][:n], lw=0.8, label="by (sensor Y, true)")
    ax_b.set_ylabel("field (µT)")
    ax_v = law_axes[1]
    ax_v.plot(t[:n], cols["v_cmd_v"][:n], lw=1.0, label="v_cmd (firmware)")
    ax_v.plot(t[:n], cols["v_act_v"][:n], lw=0.8, ls=":", label="v_act (amplifier out)")
    ax_v.set_ylabel("IPMC voltage (V)")
    if delay:
        amp = float(fw.get("amplitude_v") or 3.0)
        # Eq. 11 with phi = 3pi/2 on the true magnet angle: what the DELAY law equals at 1 Hz
        ref = [amp if math.sin(a + 1.5 * math.pi) >= 0 else 0.0 for a in cols["magnet_angle_rad"]]
        ax_v.plot(t[:n], ref[:n], lw=2.0, alpha=0.4, color="C3", label="Eq. 11, φ = 3π/2")
        resid = [c - r for c, r in zip(cols["v_cmd_v"], ref, strict=True)]
        ax_r = law_axes[2]
        ax_r.plot(t[:n], resid[:n], lw=0.8, color="C3", label="v_cmd − Eq. 11")
        ax_r.set_ylabel("residual (V)")
        big = [abs(r) > 0.5 * amp for r in resid]
        small = max((abs(r) for r, b in zip(resid, big, strict=True) if not b), default=0.0)
        ax_r.set_title(
            f"firmware minus Eq. 11 over the whole run: a different level in "
            f"{100 * sum(big) / len(resid):.1f} % of ticks, elsewhere within "
            f"{1000 * small:.1f} mV (the DAC's nearest code to 0 V)",
            fontsize=9,
        )
    ax_a = law_axes[-1]
    ax_a.plot(
        t[:n],
        [a % (2 * math.pi) for a in cols["magnet_angle_rad"][:n]],
        lw=0.8,
        color="C2",
        label="magnet angle (true, mod 2π)",
    )
    ax_a.set_ylabel("angle (rad)")
    ax_a.set_xlabel(f"simulated time t (s), {span}")
    for ax in law_axes[:-1]:
        ax.tick_params(labelbottom=False)
    ax_x = axes[-1]
    ax_x.plot(t, cols["robot_x_mm"], lw=1.0, color="k", label="robot position x")
    ax_x.set_ylabel("position (mm)")
    ax_x.set_xlabel("simulated time t (s), whole run")
    for ax in axes:
        legend_outside(ax, fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    save(fig, out)
    return out
