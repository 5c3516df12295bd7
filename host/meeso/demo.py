"""`make demo` / `python -m meeso.demo`: the main job of a fresh checkout.

No board attached: the paper's Table 1 on the virtual bench (the native firmware
in the loop), a figure of it beside the paper's numbers, and the DELAY law's
1 Hz trace. With a Due attached: identify it and record a few seconds of its
telemetry in whatever mode it is in. The demo never energises a real IPMC: on a
rig, choosing a law is the researcher's decision.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from .device.ports import list_ports


def _say(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _rig_demo(out_dir: Path) -> list[Path]:
    # The library, not the CLI: the demo sits below the CLI in the layers (architecture.md).
    from .device.connect import connect
    from .tools.csvlog import CsvLog
    from .tools.plot import plot_log

    _say("an Arduino Due is attached: identifying it and recording 5 s of telemetry")
    _say("(the demo leaves the mode as it is; choose a law with `meeso square ...` etc.)")
    csv_path = out_dir / "rig-telemetry.csv"
    with connect("auto") as rig:
        ident = rig.identify()
        print(
            f"port {rig.transport.port}: meeso fw {ident.fw} (build {ident.build}), protocol "
            f"{ident.proto}, board {ident.board} over {ident.port}, boot id {ident.boot}"
        )
        params = rig.params()
        with rig.stream(200.0, duration_s=5.0) as stream:
            log = CsvLog(
                csv_path,
                identity=ident,
                params=params,
                rate_hz=stream.rate_hz,
                port=rig.transport.port,
            )
            t0 = time.monotonic()
            try:
                for frame in stream:
                    log.write(frame, time.monotonic() - t0)
            finally:
                log.close(dropped=stream.host_drops)
    _say(f"wrote {csv_path}: {log.frames} frames, {log.gaps} gaps, {log.dropped} host drops")
    return [csv_path, plot_log(csv_path)]


def _table1_figure(table: Any, paper: dict[str, dict[str, tuple[float, float]]], out: Path) -> Path:
    import matplotlib.pyplot as plt

    from .notebook_figures import legend_outside, save

    methods = list(paper)
    dists = ["20", "40", "60"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True, layout="constrained")
    for ax, title, get in (
        (axes[0], f"simulated: {table.trials} trials, firmware in the loop", table.row),
        (axes[1], "the paper's rig experiment (its Table 1)", None),
    ):
        for i, m in enumerate(methods):
            means, cis = [], []
            for d in dists:
                if get is None:
                    mean, ci = paper[m][d]
                else:
                    st = get(m, d)
                    mean, ci = st["mean"] or 0.0, st["ci95"] or 0.0
                means.append(mean)
                cis.append(ci)
            xs = [j + (i - 1) * 0.27 for j in range(len(dists))]
            ax.bar(xs, means, width=0.25, yerr=cis, capsize=3, label=m)
        ax.set_xticks(range(len(dists)), [f"{d} mm" for d in dists])
        ax.set_xlabel("distance from the magnet's foot point (mm)")
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("time to reach the distance (s)")
    legend_outside(axes[1], title="mean ± 95 % CI")
    fig.suptitle(
        "Table 1: time to 20/40/60 mm, No Act. (off) / DC Act. (dc 3 V) / SQW Act. "
        "(delay samples=250, 3 V)",
        fontsize=10,
    )
    save(fig, out)
    return out


def _bench_demo(out_dir: Path, trials: int) -> list[Path]:
    from meeso_sim.experiments import PAPER_TABLE1, table1
    from meeso_sim.scenario import run_scenario

    _say(f"no Arduino Due attached: the paper's Table 1 on the virtual bench, {trials} trials")
    table = table1(trials=trials, out_dir=out_dir, progress=True)
    print(table.format())
    fig1 = _table1_figure(table, PAPER_TABLE1, out_dir / "table1.png")
    scenario = Path(__file__).resolve().parents[2] / "sim" / "scenarios" / "delay_law_1hz.json"
    _say(f"running {scenario.name}: the DELAY law at 1 Hz with the firmware in the loop")
    trace = run_scenario(scenario, out_dir / "delay_law_1hz", progress=True)
    from .tools.plot import plot_trace

    fig2 = plot_trace(trace, out_dir / "delay_law_1hz.png")
    return [out_dir / "table1.txt", out_dir / "table1.json", fig1, trace, fig2]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m meeso.demo", description=__doc__)
    ap.add_argument("--out", type=Path, default=Path("build/demo"), help="output folder")
    ap.add_argument("--trials", type=int, default=5, help="trials per method (virtual bench)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    written = _rig_demo(args.out) if list_ports() else _bench_demo(args.out, args.trials)
    print("\nwritten:")
    for p in written:
        print(f"  {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
