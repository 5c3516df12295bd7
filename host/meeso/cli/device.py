"""Device commands: ports, info, status, off, dc, sine, square, delay, params,
get, set, clear, ping, reset."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from .. import contract
from ..device.ports import list_ports
from ..device.protocol import Reply, fault_names
from ..device.rig import OUTPUT_CAL_NAMES, ParamInfo, Rig, Value, parse_value
from ..errors import UsageError
from .common import EXIT_OK, connect, emit


def _reply_dict(reply: Reply) -> dict[str, Any]:
    return {"command": reply.command, **reply.values}


def _reply_text(reply: Reply) -> str:
    values = " ".join(f"{k}={v}" for k, v in reply.values.items())
    return f"ok {reply.command} {values}".rstrip()


def cmd_ports(args: argparse.Namespace) -> int:
    from ..device.ports import running_benches

    ports = list_ports()
    benches = running_benches()
    if args.json:
        emit(
            args,
            {"ports": [p.as_dict() for p in ports], "benches": [b.as_dict() for b in benches]},
            "",
        )
        return EXIT_OK
    if not ports:
        print("no Arduino Due found (looked for USB 2341:003E/003D)")
    for p in ports:
        sn = f" serial={p.serial_number}" if p.serial_number else ""
        print(f"{p.device}  {p.kind} port  {p.vid:04X}:{p.pid:04X}{sn}  {p.description}")
    for b in benches:
        print(f"{b.link}  virtual bench (meeso bench, pid {b.pid}) on {b.pty}")
    if not benches:
        print("no virtual bench running (start one with `meeso bench`)")
    elif not ports and len(benches) == 1:
        print("--port auto uses the virtual bench")
    elif not ports:
        print("--port auto will ask which bench: pass --port with one of the paths above")
    return EXIT_OK


def _status_dict(rig: Rig) -> dict[str, Any]:
    st = rig.status()
    d = asdict(st)
    d["faults_names"] = fault_names(st.faults)
    d["latched_names"] = fault_names(st.latched)
    return d


def _volts_text(d: dict[str, Any]) -> str:
    if d["mode"] == "off":
        # the 0 V code is the DAC code nearest 0 V; its exact volts are quantisation, not a command
        return (
            f"output OFF: 0 V, amplifier disabled (dac_code {d['dac_code']}, the code nearest "
            f"0 V: {d['v_cmd_v'] * 1000:+.1f} mV)"
        )
    return f"v_cmd {d['v_cmd_v']:+.4f} V  dac_code {d['dac_code']}"


def _status_text(d: dict[str, Any]) -> str:
    faults = ",".join(d["faults_names"]) or "none"
    latched = ",".join(d["latched_names"]) or "none"
    return (
        f"mode {d['mode']}  lock {d['lock']}  theta {d['theta_rad']:.4f} rad  "
        f"freq {d['freq_hz']:.3f} Hz\n"
        f"{_volts_text(d)}\n"
        f"faults {faults}  latched {latched}\n"
        f"overruns {d['overruns']}  tele_drops {d['tele_drops']}  rx_drops {d['rx_drops']}  "
        f"samples {d['samples']}  tick {d['tick']}"
    ) + _cal_text(d)


def _cal_text(d: dict[str, Any]) -> str:
    if d["cal"] == "flash":
        return f"\ncalibration from flash (record {d['cal_seq']})"
    if d["cal"] == "defaults":
        return "\ncalibration: defaults (none saved in flash; `meeso params --save` stores it)"
    return ""  # a firmware without the calibration store


def cmd_info(args: argparse.Namespace) -> int:
    with connect(args) as rig:
        ident = rig.identify()
        st = _status_dict(rig)
        port = rig.transport.port
    data = {"port": port, **asdict(ident), "status": st}
    text = (
        f"port {port}: meeso fw {ident.fw} (build {ident.build}), protocol {ident.proto}, "
        f"board {ident.board} over {ident.port}, boot id {ident.boot}\n" + _status_text(st)
    )
    emit(args, data, text)
    return EXIT_OK


def cmd_status(args: argparse.Namespace) -> int:
    with connect(args) as rig:
        d = _status_dict(rig)
    emit(args, d, _status_text(d))
    return EXIT_OK


def _run_reply(args: argparse.Namespace, fn_name: str, **kwargs: Any) -> int:
    with connect(args) as rig:
        reply: Reply = getattr(rig, fn_name)(**kwargs)
        timeout_ms = int(rig.get("sup.host_timeout_ms")) if fn_name != "off" else 0
    text = _reply_text(reply)
    data = _reply_dict(reply)
    if fn_name != "off":
        # a one-shot command: the law stays on after it exits, and it says so
        data["left_running"] = fn_name
        if timeout_ms:
            text += (
                f"\nnote: sup.host_timeout_ms={timeout_ms}: the device switches {fn_name} off "
                f"{timeout_ms / 1000:g} s after the last host line (`meeso set "
                "sup.host_timeout_ms 0` keeps it running without a host)"
            )
            data["host_timeout_ms"] = timeout_ms
        else:
            text += f"\nleft running: {fn_name} on the IPMC; `meeso off` stops it"
    emit(args, data, text)
    return EXIT_OK


def cmd_off(args: argparse.Namespace) -> int:
    return _run_reply(args, "off")


def cmd_dc(args: argparse.Namespace) -> int:
    return _run_reply(args, "dc", voltage_v=args.voltage_v)


def cmd_sine(args: argparse.Namespace) -> int:
    return _run_reply(
        args, "sine", amplitude_v=args.amplitude, phase_deg=args.phase, offset_v=args.offset
    )


def cmd_square(args: argparse.Namespace) -> int:
    return _run_reply(
        args, "square", amplitude_v=args.amplitude, phase_deg=args.phase, duty=args.duty
    )


def cmd_delay(args: argparse.Namespace) -> int:
    return _run_reply(args, "delay", samples=args.samples, amplitude_v=args.amplitude)


def _restore(rig: Rig, path: Path) -> dict[str, Value]:
    """Re-apply a saved `meeso params --json` file: calibration and settings, never the
    mode (restoring must not energise the IPMC) nor the telemetry rate."""
    try:
        saved = {p["name"]: p["value"] for p in json.loads(path.read_text())["params"]}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UsageError(f"{path} is not a `meeso params --json` file ({exc})") from exc
    table = {p.name: p for p in rig.params()}
    unknown = sorted(set(saved) - set(table))
    if unknown:
        raise UsageError(f"{path} names parameters this firmware lacks: {', '.join(unknown)}")
    applied: dict[str, Value] = {}
    if all(n in saved for n in OUTPUT_CAL_NAMES):
        applied.update(rig.output_calibration(*(saved[n] for n in OUTPUT_CAL_NAMES)))
    for name, value in saved.items():
        if name in ("mode", "tele.rate_hz", "term.echo") or name in OUTPUT_CAL_NAMES:
            continue  # never the law, the stream, or a person's terminal echo
        if parse_value(table[name].value) != parse_value(str(value)):
            applied[name] = rig.set(name, value)
    return applied


def _param_json(p: ParamInfo) -> dict[str, Any]:
    """A parameter with numbers as JSON numbers (an enum's value stays its name)."""
    d = asdict(p)
    for key in ("min", "max", "value", "default"):
        if isinstance(d.get(key), str):
            d[key] = parse_value(d[key])
    return d


def _contract_table() -> list[ParamInfo]:
    """The parameter table as the contract defines it (no board): value = the default."""
    return [
        ParamInfo(
            index=spec.index,
            name=spec.name,
            type=spec.type,
            unit=spec.unit,
            min=bound_text(spec, spec.min),
            max=bound_text(spec, spec.max),
            value=spec.default,
            default=spec.default,
            readonly=spec.readonly,
            meaning=spec.meaning,
        )
        for spec in contract.PARAMS
    ]


def bound_text(spec: contract.ParamSpec, value: float) -> str:
    """A range bound as the device prints it (floats to 7 significant digits)."""
    return f"{value:.7g}" if spec.type == "f" else str(int(value))


def _restore_and_save(rig: Rig, restore: str | None, save: bool) -> tuple[dict[str, Any], str]:
    """`params --restore FILE` and/or `--save` (in that order): what was done, as data and text."""
    data: dict[str, Any] = {}
    text: list[str] = []
    if restore is not None:
        applied = _restore(rig, Path(restore))
        lines = [f"{n}={v}" for n, v in applied.items()] or ["nothing differed"]
        data["applied"] = applied
        text.append("restored:\n  " + "\n  ".join(lines))
    if save:
        data["cal_seq"] = rig.save()
        text.append(
            f"calibration (cal.*, out.cal_*) saved in flash as record {data['cal_seq']}; "
            "the next boot loads it"
        )
    return data, "\n".join(text)


def cmd_params(args: argparse.Namespace) -> int:
    if args.offline:
        if args.restore is not None or args.save:
            raise UsageError("--restore and --save need a board; leave out --offline")
        table = _contract_table()
        source = "contract"
    else:
        with connect(args) as rig:
            if args.restore is not None or args.save:
                data, text = _restore_and_save(rig, args.restore, args.save)
                emit(args, data, text)
                return EXIT_OK
            table = rig.params()
        source = "device"
    if args.json:
        emit(args, {"source": source, "params": [_param_json(p) for p in table]}, "")
        return EXIT_OK
    width = max((len(p.name) for p in table), default=4)
    value_col = "" if args.offline else f"  {'value':<8}"
    print(
        f"{'#':>2}  {'name':<{width}}  type  {'unit':<4}  {'range':<24}  {'default':<8}  "
        f"ro{value_col}  meaning"
    )
    for p in table:
        spec = contract.PARAM_BY_NAME.get(p.name)
        rng = "|".join(spec.values) if spec and spec.values else f"[{p.min}, {p.max}]"
        default = p.default if p.default is not None else "?"
        ro = "?" if p.readonly is None else ("y" if p.readonly else "-")
        value = "" if args.offline else f"  {p.value:<8}"
        print(
            f"{p.index:>2}  {p.name:<{width}}  {p.type:<4}  {p.unit:<4}  {rng:<24}  {default:<8}  "
            f"{ro:<2}{value}  {p.meaning}"
        )
    if args.offline:
        print("(from the contract this host was built with; without --offline: from the board)")
    return EXIT_OK


def cmd_get(args: argparse.Namespace) -> int:
    with connect(args) as rig:
        value = rig.get(args.name)
    emit(args, {"name": args.name, "value": value}, f"{args.name}={value}")
    return EXIT_OK


def cmd_set(args: argparse.Namespace) -> int:
    with connect(args) as rig:
        applied = rig.set(args.name, args.value)
    emit(args, {"name": args.name, "value": applied}, f"{args.name}={applied}")
    return EXIT_OK


def cmd_clear(args: argparse.Namespace) -> int:
    with connect(args) as rig:
        latched = rig.clear()
    names = fault_names(latched)
    emit(
        args,
        {"latched_before": f"{latched:x}", "latched_before_names": names},
        f"cleared latched faults: {', '.join(names) or 'none'}",
    )
    return EXIT_OK


def cmd_ping(args: argparse.Namespace) -> int:
    import time

    with connect(args) as rig:
        t0 = time.perf_counter()
        tick = rig.ping()
        rtt_ms = (time.perf_counter() - t0) * 1000.0
    emit(args, {"tick": tick, "rtt_ms": rtt_ms}, f"pong: tick {tick}, round trip {rtt_ms:.2f} ms")
    return EXIT_OK


def cmd_reset(args: argparse.Namespace) -> int:
    with connect(args) as rig:
        old = rig.boot_id
        ident = rig.reset()
    emit(
        args,
        {"old_boot": old, "boot": ident.boot},
        f"board reset: boot id {old} -> {ident.boot}",
    )
    return EXIT_OK


def _value(text: str) -> int | float | str:
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def add_parsers(sub: argparse._SubParsersAction[Any], common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("ports", parents=[common], help="list Arduino Due serial ports")
    p.set_defaults(func=cmd_ports)

    p = sub.add_parser("info", parents=[common], help="identify the board and show its status")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser(
        "status", parents=[common], help="mode, lock, angle, volts, faults and counters"
    )
    p.set_defaults(func=cmd_status)

    p = sub.add_parser("off", parents=[common], help="output OFF: 0 V, amplifier disabled")
    p.set_defaults(func=cmd_off)

    p = sub.add_parser("dc", parents=[common], help="constant volts on the IPMC")
    p.add_argument("voltage_v", type=float, metavar="V", help="volts, -3..3")
    p.set_defaults(func=cmd_dc)

    p = sub.add_parser(
        "sine",
        parents=[common],
        help="Eq. 10: V = A sin(theta + phase) + offset on the magnet angle",
        description="Keys left out keep their current values on the device.",
    )
    p.add_argument("--amplitude", type=float, metavar="V", help="amplitude_v, 0..3")
    p.add_argument("--phase", type=float, metavar="DEG", help="phase_deg, -360..360")
    p.add_argument("--offset", type=float, metavar="V", help="offset_v, -3..3")
    p.set_defaults(func=cmd_sine)

    p = sub.add_parser(
        "square",
        parents=[common],
        help="Eq. 11: V = A while sin(theta + phase) >= 0 (duty 0.5), else 0",
        description="Keys left out keep their current values on the device.",
    )
    p.add_argument("--amplitude", type=float, metavar="V", help="amplitude_v, 0..3")
    p.add_argument("--phase", type=float, metavar="DEG", help="phase_deg, -360..360")
    p.add_argument("--duty", type=float, help="fraction of a turn at the high level, 0..1")
    p.set_defaults(func=cmd_square)

    p = sub.add_parser(
        "delay",
        parents=[common],
        help="Eq. 13: high when the sensor axis K samples ago was above its midpoint",
    )
    p.add_argument("--samples", type=int, metavar="K", help="delay in 1 ms samples, 1..2000")
    p.add_argument("--amplitude", type=float, metavar="V", help="high level, 0..3")
    p.set_defaults(func=cmd_delay)

    p = sub.add_parser(
        "params",
        parents=[common],
        help="the parameter table: names, units, ranges, defaults, current values",
        description="List the parameters with units, ranges, defaults and meanings: from the "
        "board (with current values), or with --offline from the contract, no board needed. "
        "Save a rig's configuration with `meeso params --json > rig.json`; "
        "`meeso params --restore rig.json` re-applies it (calibrations and settings, never the "
        "mode); `meeso params --save` keeps the calibration in the board's flash over a power "
        "cycle (docs/calibration.md).",
    )
    p.add_argument("--restore", metavar="FILE.json", help="re-apply a saved `params --json` file")
    p.add_argument(
        "--save",
        action="store_true",
        help="store the calibration (cal.*, out.cal_*) in the board's flash, loaded at every "
        "boot; only while the output is OFF (after --restore when both are given)",
    )
    p.add_argument(
        "--offline",
        action="store_true",
        help="list the table from the contract (the firmware this host matches); no board",
    )
    p.set_defaults(func=cmd_params)

    p = sub.add_parser("get", parents=[common], help="read one parameter")
    p.add_argument("name", help="parameter name, e.g. sine.amplitude_v (see `meeso params`)")
    p.set_defaults(func=cmd_get)

    p = sub.add_parser(
        "set", parents=[common], help="write one parameter; prints the value the device applied"
    )
    p.add_argument("name", help="parameter name (see `meeso params`)")
    p.add_argument("value", type=_value, help="number, enum name (delay.axis y) or 0/1")
    p.set_defaults(func=cmd_set)

    p = sub.add_parser("clear", parents=[common], help="clear latched faults")
    p.set_defaults(func=cmd_clear)

    p = sub.add_parser("ping", parents=[common], help="liveness check with round-trip time")
    p.set_defaults(func=cmd_ping)

    p = sub.add_parser("reset", parents=[common], help="reboot the board (settings to defaults)")
    p.set_defaults(func=cmd_reset)
