"""`bench` (the real-time virtual bench), `bench run`, `sim sweep|table1|render`, `flash`.

The simulator (meeso_sim) is imported only when one of its commands runs, so
the rest of the CLI works without it.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

from .. import contract
from ..errors import UsageError
from .common import EXIT_OK, emit

CALIBRATED_HELP = "start with the field source's geometric cal.* loaded (else firmware defaults)"


def _sim(module: str) -> ModuleType:
    try:
        return importlib.import_module(f"meeso_sim.{module}")
    except ImportError as exc:
        raise UsageError(
            f"the simulator module meeso_sim.{module} is not available ({exc}); "
            "install the project (make setup)"
        ) from exc


def cmd_bench(args: argparse.Namespace) -> int:
    if getattr(args, "bench_cmd", None) == "run":
        return cmd_bench_run(args)
    if getattr(args, "bench_cmd", None) == "magnet":
        return cmd_bench_magnet(args)
    if getattr(args, "bench_cmd", None) == "fault":
        return cmd_bench_fault(args)
    from ..device.ports import bench_links, claim_bench_link, control_path, release_bench_link
    from ..vbench import run_bench_process

    published = args.link is None  # the default links are the ones `--port auto` looks for
    link = claim_bench_link() if published else Path(args.link)
    control = args.control or (str(control_path(link)) if published else None)
    # A fresh boot id per start, as a board's: the seed is random unless given.
    seed = args.seed if args.seed is not None else int.from_bytes(os.urandom(4), "little")
    if published and link != bench_links()[0]:
        print(
            f"note: another virtual bench already runs at {bench_links()[0]}; this one is "
            f"{link}. With both running, --port auto asks which: pass --port {link}.",
            file=sys.stderr,
        )
    magnet = "magnet turning at 1 Hz"
    if args.magnet_hz is not None or args.magnet_angle_deg is not None:
        hz = 1.0 if args.magnet_hz is None else args.magnet_hz
        magnet = f"magnet at {hz:g} Hz" if hz else "magnet held still"
        if args.magnet_angle_deg is not None:
            magnet += f" from {args.magnet_angle_deg:g} deg"
    print(
        f"virtual bench: native firmware in real time, {magnet}; Ctrl-C stops it. Other meeso "
        f"commands find it with the default --port auto (no board attached), or --port {link}; "
        "`meeso bench magnet --hz 0` stops its magnet.",
        file=sys.stderr,
    )
    try:
        return run_bench_process(
            args.source,
            seed,
            str(link),
            control,
            calibrated=args.calibrated,
            json_out=args.json,
            magnet_hz=args.magnet_hz,
            magnet_angle_deg=args.magnet_angle_deg,
        )
    finally:
        if published:
            release_bench_link(link)


def _bench_control(port: str) -> str:
    """The control socket of the bench `port` names (auto: the one running bench)."""
    from ..device.ports import control_path, running_benches
    from ..errors import NoBoardError, SeveralBoardsError

    benches = running_benches()
    if port != "auto":
        for b in benches:
            if port in (b.link, b.pty) and b.control:
                return b.control
        ctl = control_path(Path(port))
        if ctl.exists():
            return str(ctl)
        raise UsageError(f"{port} is not a running `meeso bench` with a control socket")
    live = [b for b in benches if b.control]
    if not live:
        raise NoBoardError("no `meeso bench` is running; start one in another terminal")
    if len(live) > 1:
        raise SeveralBoardsError([b.link for b in live], what="virtual benches")
    return str(live[0].control)


def cmd_bench_magnet(args: argparse.Namespace) -> int:
    from ..vbench import BenchClient

    if args.hz is None and args.angle_deg is None:
        raise UsageError("give --hz (0 stops the magnet) and/or --angle-deg")
    client = BenchClient(_bench_control(args.port))
    try:
        reply = client.call("magnet", hz=args.hz, angle_deg=args.angle_deg)
    finally:
        client.close()
    hz, angle = float(reply["hz"]), float(reply["angle_deg"])
    text = (
        f"magnet stopped at {angle:.0f} deg" if hz == 0 else f"magnet turning at {hz:g} Hz"
    ) + f" (now at {angle:.1f} deg)"
    emit(args, {"hz": hz, "angle_deg": angle}, text)
    return EXIT_OK


def cmd_bench_fault(args: argparse.Namespace) -> int:
    from ..vbench import BenchClient

    client = BenchClient(_bench_control(args.port))
    try:
        client.inject_fault(args.fault, not args.clear)
    finally:
        client.close()
    state = "cleared" if args.clear else "active"
    emit(args, {"fault": args.fault, "active": not args.clear}, f"bench fault {args.fault} {state}")
    return EXIT_OK


def cmd_bench_run(args: argparse.Namespace) -> int:
    scenario = Path(args.scenario)
    if not scenario.is_file():
        raise UsageError(f"scenario file {scenario} does not exist")
    mod = _sim("scenario")
    trace = mod.run_scenario(
        scenario, Path(args.out), progress=not args.quiet, **_model_kw(args, None)
    )
    from ..tools.plot import plot_trace

    png = plot_trace(trace)
    emit(args, {"trace": str(trace), "png": str(png)}, f"wrote {trace} and {png}")
    return EXIT_OK


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected numbers like -3,-2,0,2,3") from None


def _executor(args: argparse.Namespace) -> Any:
    """The executor of --executor/--scheduler/--workers (a context manager)."""
    mod = _sim("executor")
    try:
        return mod.make_executor(args.executor, scheduler=args.scheduler, workers=args.workers)
    except (ValueError, RuntimeError) as exc:
        raise UsageError(str(exc)) from exc


def _table_of(args: argparse.Namespace) -> tuple[int, ...] | None:
    if args.scheme != "table":
        if args.table_file:
            raise UsageError("--table-file goes with --scheme table")
        return None
    if not args.table_file:
        raise UsageError("--scheme table needs --table-file FILE.csv (angle_deg,volts)")
    from ..table_law import TableError, load_table

    try:
        got = load_table(args.table_file)
    except TableError as exc:
        raise UsageError(str(exc)) from exc
    if got.warning:
        print(got.warning, file=sys.stderr)
    return got.table_mv


def cmd_sim_sweep(args: argparse.Namespace) -> int:
    mod = _sim("experiments")
    table_mv = _table_of(args)
    with _executor(args) as ex:
        result: dict[str, Any] = mod.sweep(
            scheme=args.scheme,
            values_v=args.values,
            phases_deg=args.phases,
            trials=args.trials,
            controller=args.controller,
            out_dir=Path(args.out),
            progress=not args.quiet,
            executor=ex,
            table_mv=table_mv,
            **_model_kw(args),
        )
    lines = [f"wrote {Path(args.out) / 'results.json'}"]
    for sc in result.get("scenarios", []):
        sp = sc.get("speed_x0_mm_s", {})
        lines.append(
            f"  {sc.get('scheme')} value {sc.get('value_v')} V phase {sc.get('phase_deg')} deg: "
            f"speed at x0 {sp.get('mean', float('nan')):.3f} +- {sp.get('ci95', float('nan')):.3f}"
            " mm/s"
        )
    emit(args, result, "\n".join(lines))
    return EXIT_OK


def cmd_sim_search(args: argparse.Namespace) -> int:
    mod = _sim("search")
    try:
        return int(mod.run_from_args(args))
    except ValueError as exc:
        raise UsageError(str(exc)) from exc


def cmd_sim_table1(args: argparse.Namespace) -> int:
    mod = _sim("experiments")
    with _executor(args) as ex:
        table = mod.table1(
            trials=args.trials,
            out_dir=Path(args.out),
            progress=not args.quiet,
            executor=ex,
            **_model_kw(args),
        )
    text = table.format()
    if args.json:
        data = table.as_dict() if hasattr(table, "as_dict") else {"table": text}
        emit(args, data, text)
    else:
        print(text)
    return EXIT_OK


def cmd_sim_render(args: argparse.Namespace) -> int:
    scenario = Path(args.scenario)
    if not scenario.is_file():
        raise UsageError(f"scenario file {scenario} does not exist")
    if args.model != "3d":
        raise UsageError("render draws the 3D model: give --model 3d")
    mod = _sim("render")
    paths = mod.render_scenario(scenario, Path(args.out), medium=args.medium)
    emit(
        args, {k: str(v) for k, v in paths.items()}, "\n".join(f"wrote {v}" for v in paths.values())
    )
    return EXIT_OK


def _model_kw(args: argparse.Namespace, default: str | None = "reduced") -> dict[str, str]:
    """--model/--medium for the simulator, only when they change something (the reduced
    model is the default; a scenario's own "model" key holds unless --model is given)."""
    kw = {}
    if args.model is not None and args.model != default:
        kw["model"] = args.model
    if args.medium is not None:
        kw["medium"] = args.medium
    return kw


def _model_args(p: argparse.ArgumentParser, default: str | None = "reduced") -> None:
    p.add_argument(
        "--model",
        choices=("reduced", "3d"),
        default=default,
        help="reduced (planar, two foot pitches; the default) or 3d (MuJoCo, docs/simulation.md)",
    )
    p.add_argument(
        "--medium",
        choices=("paper", "rig"),
        default=None,
        help="paper (the paper's model: no viscous water, no tether; default) or rig "
        "(water drag and the tether, as in the experiment)",
    )


def cmd_flash(args: argparse.Namespace) -> int:
    from ..device.ports import resolve_port
    from ..tools.flash import DEFAULT_FQBN, flash

    port = resolve_port(args.port, allow_bench=False)  # never "flash" the virtual bench
    cmd = flash(
        port,
        fqbn=args.fqbn or DEFAULT_FQBN,
        binary=Path(args.bin) if args.bin else None,
        tool=args.tool,
        say=lambda m: print(m, file=sys.stderr),
    )
    emit(args, {"port": port, "command": cmd}, f"flashed {port}")
    return EXIT_OK


def _executor_arguments(p: argparse.ArgumentParser) -> None:
    """--executor local|dask, --scheduler, --workers (docs/scaling.md)."""
    p.add_argument(
        "--executor",
        choices=("local", "dask"),
        default="local",
        help="local: processes on this machine (default); dask: a dask.distributed cluster",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler tcp://HOST:8786 (default $MEESO_DASK_SCHEDULER); local:N starts "
        "an N-worker cluster on 127.0.0.1 for the run",
    )
    p.add_argument(
        "--workers", type=int, metavar="N", help="local: processes (default: the CPU count)"
    )


def _search_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", choices=("reduced", "3d"), default="reduced")
    p.add_argument("--objective", choices=("speed_x0", "time_to_60mm"), default="speed_x0")
    p.add_argument(
        "--energy-weight",
        type=float,
        default=0.0,
        metavar="W",
        help="fitness cost per mJ/rev of IPMC energy (in mm/s, or s for time_to_60mm)",
    )
    p.add_argument("--budget", type=int, default=200, help="law evaluations (default 200)")
    p.add_argument("--trials", type=int, default=10, help="trials per evaluation (default 10)")
    p.add_argument("--fresh-trials", type=int, default=30, help="trials of the final check")
    p.add_argument("--seed", type=int, default=1, help="base of every trial seed")
    p.add_argument(
        "--verify-controller",
        choices=("firmware", "ideal"),
        default="firmware",
        help="the final check on fresh trials: the firmware in the loop (TABLE law, default)",
    )
    p.add_argument("--out", required=True, metavar="DIR")
    _executor_arguments(p)


def add_parsers(sub: argparse._SubParsersAction[Any], common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "bench",
        parents=[common],
        help="run the real-time virtual bench (native firmware on a pty); `bench run` a scenario",
        description="Without a sub-command: starts the native firmware in real time on a "
        "pseudo-terminal, prints port=<path>, and runs until Ctrl-C. Every meeso command "
        "works against it with --port <path>.",
    )
    p.add_argument(
        "--link",
        metavar="PATH",
        help="publish the pty as this symlink (default: the per-user path --port auto checks)",
    )
    p.add_argument(
        "--control",
        metavar="SOCKET",
        help='JSON-lines control socket: {"cmd": "angle"} (true magnet angle), {"cmd": "fault", '
        f'"fault": "{"|".join(contract.NATIVE_FAULTS)}", "active": true}}, '
        '{"cmd": "reset"}, {"cmd": "state"}',
    )
    p.add_argument(
        "--source",
        default="sim",
        help="field source: sim (default: the simulator's magnet and sensor geometry) or dipole "
        "(a bare analytic dipole)",
    )
    p.add_argument(
        "--seed", type=int, help="emulator noise and boot-id seed (default: fresh each start)"
    )
    p.add_argument(
        "--magnet-hz",
        type=float,
        metavar="HZ",
        help="the magnet's turning rate (default 1; 0 holds it still, to practise calibrate zero)",
    )
    p.add_argument(
        "--magnet-angle-deg", type=float, metavar="DEG", help="the magnet's angle at the start"
    )
    p.set_defaults(calibrated=True)
    p.add_argument("--calibrated", action="store_true", help=CALIBRATED_HELP + " (the default)")
    p.add_argument(
        "--uncalibrated",
        dest="calibrated",
        action="store_false",
        help="start from the firmware's default cal.* (to practise `meeso calibrate sensor`)",
    )
    p.set_defaults(func=cmd_bench)
    bsub = p.add_subparsers(dest="bench_cmd", metavar="{run,magnet,fault}")
    r = bsub.add_parser(
        "run",
        parents=[common],
        help="run a scenario JSON in simulated time (as fast as possible), write trace.csv",
    )
    r.add_argument("scenario", metavar="SCENARIO.json")
    r.add_argument("--out", required=True, metavar="DIR")
    _model_args(r, default=None)
    r.set_defaults(func=cmd_bench_run)
    m = bsub.add_parser(
        "magnet",
        parents=[common],
        help="stop, turn or turn to an angle the magnet of a running bench",
        description="Talks to a running `meeso bench` (its control socket): --hz 0 holds the "
        "magnet still, --angle-deg puts it at an angle, --hz F turns it at F Hz.",
    )
    m.add_argument("--hz", type=float, help="turning rate, Hz (0: hold still)")
    m.add_argument("--angle-deg", type=float, metavar="DEG", help="put the magnet at this angle")
    m.set_defaults(func=cmd_bench_magnet)

    f = bsub.add_parser(
        "fault",
        parents=[common],
        help="inject (or --clear) a fault on a running bench: sensor, bus or output chain",
        description="Talks to a running `meeso bench` (its control socket). Sensor and bus "
        "faults force 0 V; loop_open, amp_gain and amp_offset change only what the output "
        "read-back measures, so `meeso selftest` fails.",
    )
    f.add_argument("fault", choices=sorted(contract.NATIVE_FAULTS), help="the fault")
    f.add_argument("--clear", action="store_true", help="end the fault instead")
    f.set_defaults(func=cmd_bench_fault)

    s = sub.add_parser("sim", help="simulator experiments (sweep, table1, search, render)")
    ssub = s.add_subparsers(dest="sim_cmd", required=True, metavar="{sweep,table1,search,render}")
    w = ssub.add_parser(
        "sweep", parents=[common], help="speed vs distance for a law over values/phases (Fig. 4)"
    )
    w.add_argument("--scheme", choices=("dc", "sine", "square", "table"), default="dc")
    w.add_argument(
        "--table-file",
        metavar="FILE.csv",
        help="--scheme table: the law (angle_deg,volts, as `meeso table`); --phases its phases",
    )
    w.add_argument("--values", type=_floats, metavar="V,V,..", help="volts (default: the paper's)")
    w.add_argument("--phases", type=_floats, metavar="DEG,..", help="phases (sine/square)")
    w.add_argument("--trials", type=int, default=30)
    w.add_argument("--controller", choices=("ideal", "firmware"), default="ideal")
    w.add_argument("--out", required=True, metavar="DIR")
    _model_args(w)
    _executor_arguments(w)
    w.set_defaults(func=cmd_sim_sweep)
    t = ssub.add_parser(
        "table1", parents=[common], help="the paper's Table 1 with the firmware in the loop"
    )
    t.add_argument("--trials", type=int, default=30)
    t.add_argument("--out", required=True, metavar="DIR")
    _model_args(t)
    _executor_arguments(t)
    t.set_defaults(func=cmd_sim_table1)
    q = ssub.add_parser(
        "search",
        parents=[common],
        help="CMA-ES search for the fastest law V(theta), re-checked with the firmware",
        description="Searches a clipped Fourier law on the TABLE law's 64 points; writes "
        "DIR/best.csv (uploadable with `meeso table`), history.json and plots "
        "(docs/simulation.md).",
    )
    _search_arguments(q)
    q.set_defaults(func=cmd_sim_search)
    rd = ssub.add_parser(
        "render",
        parents=[common],
        help="3D model: a still of the robot in the trough and an animation of two gait cycles",
    )
    rd.add_argument("scenario", metavar="SCENARIO.json")
    rd.add_argument("--out", required=True, metavar="DIR")
    _model_args(rd, default="3d")
    rd.set_defaults(func=cmd_sim_render)

    f = sub.add_parser(
        "flash",
        parents=[common],
        help="upload the firmware (arduino-cli, or bossac with --bin)",
        description="Uploads with arduino-cli (compile first: make firmware), or with bossac "
        "after the deliberate 1200-baud bootloader touch.",
    )
    f.add_argument("--fqbn", help="board id (default arduino:sam:arduino_due_x, native port)")
    f.add_argument("--bin", metavar="FILE.bin", help="compiled firmware (for bossac)")
    f.add_argument("--tool", choices=("auto", "arduino-cli", "bossac"), default="auto")
    f.set_defaults(func=cmd_flash)
