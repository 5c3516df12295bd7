"""`stream` (telemetry to CSV) and `plot` (CSV to PNG)."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

from ..errors import ConnectionProblem, UsageError
from ..tools.csvlog import CsvLog, OutputCalibration
from ..tools.live import UdpJsonSink, frame_record, monitor_line, monitor_screen, write_mat
from .common import EXIT_OK, Progress, connect, emit


def _install_sigint(handler: Any) -> Any:
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGINT, handler)


def _restore_sigint(old: Any) -> None:
    if old is not None:
        signal.signal(signal.SIGINT, old)


def _mode_left(rig: Any) -> str | None:
    """The mode still active on the device when a command ends (None: unknown)."""
    try:
        return str(rig.get("mode"))
    except Exception:  # a lost link: nobody can say
        return None


def _left_text(mode: str | None) -> str:
    if mode is None:
        return "left running: unknown (the link is gone); telemetry off"
    if mode == "off":
        return "left running: nothing (output OFF); telemetry off"
    return f"left running: {mode} on the IPMC (telemetry off); `meeso off` stops it"


def _notes(log: CsvLog, notes: list[str], progress: Progress, host_t_s: float) -> None:
    while notes:
        note = notes.pop(0)
        log.note(f"{note} (noticed at host_t_s={host_t_s:.3f})")
        progress(note)


def check_rate(rate_hz: float) -> float:
    """The rate the device will apply (1000 / whole ticks), or a UsageError for one it
    refuses: the device takes whole Hz from 1 to 1000 (`tele.rate_hz`)."""
    if not 1 <= rate_hz <= 1000 or rate_hz != int(rate_hz):
        raise UsageError(
            f"--rate {rate_hz:g}: the device streams whole Hz from 1 to 1000 "
            "(1000 / a whole number of 1 ms ticks: 1000, 500, 250, 200, 100, 50, 10, 1, ...)"
        )
    return 1000.0 / round(1000.0 / rate_hz)


def cmd_stream(args: argparse.Namespace) -> int:
    if args.duration is not None and args.duration <= 0:
        raise UsageError("--duration must be positive (leave it out to record until Ctrl-C)")
    applied_hz = check_rate(args.rate)
    if applied_hz != args.rate:
        print(
            f"note: {args.rate:g} Hz is not a whole number of 1 ms ticks; the device streams "
            f"every {round(1000 / args.rate)} ticks, {applied_hz:.6g} Hz (the CSV records both)",
            file=sys.stderr,
        )
    out = Path(args.out)
    mat_out: Path | None = None
    if out.suffix.lower() == ".mat":
        # the CSV is written as frames come (whole even after Ctrl-C); the .mat from it at the end
        mat_out, out = out, out.with_suffix(".csv")
    elif out.suffix.lower() != ".csv":
        raise UsageError(f"--out {out}: give FILE.csv, or FILE.mat (MATLAB, with FILE.csv beside)")
    sink = UdpJsonSink(args.plotjuggler) if args.plotjuggler else None
    progress = Progress(args)
    interrupted = False
    ended = ""
    resets: list[str] = []

    def on_reset(_rig: object, old: str | None, new: str) -> None:
        resets.append(f"device reset: boot {old} -> {new}; settings and stream re-applied")

    # reapply: a board that resets mid-recording gets its settings and stream back
    with connect(args, reapply=True, on_reset=on_reset) as rig:
        ident = rig.identify()
        params = rig.params()
        rig.adopt(params)
        host_timeout_ms = next(
            (float(p.value) for p in params if p.name == "sup.host_timeout_ms"), 0
        )
        if host_timeout_ms > 0:
            # a recording sends nothing for minutes: keep the supervisor fed
            rig.start_keepalive(min(0.2, host_timeout_ms / 4000.0))
        stream = rig.stream(args.rate, duration_s=args.duration)
        log = CsvLog(
            out,
            identity=ident,
            params=params,
            rate_hz=stream.rate_hz,
            port=rig.transport.port,
            requested_rate_hz=args.rate,
        )
        t0 = time.monotonic()
        next_report = t0 + 1.0
        # Ctrl-C sets a flag instead of raising mid-row, so the log stays whole.
        old_handler = _install_sigint(lambda *_: stream.request_stop())
        try:
            last_seq = -1
            for frame in stream:
                now = time.monotonic()
                if frame.seq < last_seq:
                    # the first frame of the new boot: older frames were still queued
                    # when the banner came, so the note goes here, between the boots
                    _notes(log, resets, progress, now - t0)
                last_seq = frame.seq
                log.write(frame, now - t0)
                if sink is not None:
                    sink.send(frame_record(frame, now - t0, log.cal.volts(frame.dac_code)))
                if now >= next_report:
                    next_report = now + 1.0
                    progress(
                        f"streaming {now - t0:5.1f} s: {log.frames} frames, {log.gaps} gaps, "
                        f"{stream.host_drops} host drops"
                    )
        except KeyboardInterrupt:
            interrupted = True  # Ctrl-C ends a recording; the file is still complete
        except ConnectionProblem:
            ended = "disconnected"
            raise
        except BaseException:
            ended = "error"
            raise
        finally:
            interrupted = interrupted or stream.stop_requested
            if not ended:
                ended = "interrupted" if interrupted else "duration"
            _restore_sigint(old_handler)
            stream.close()
            _notes(log, resets, progress, time.monotonic() - t0)
            log.close(dropped=stream.host_drops, ended=ended)
            progress.done()
            mode = _mode_left(rig)
    elapsed = time.monotonic() - t0
    data: dict[str, Any] = {
        "out": str(out),
        "frames": log.frames,
        "gaps": log.gaps,
        "dropped": log.dropped,
        "rate_hz": stream.rate_hz,
        "seconds": elapsed,
        "interrupted": interrupted,
        "ended": ended,
        "left_running": mode,
    }
    if sink is not None:
        sink.close()
        data["plotjuggler"] = {"target": f"{sink.addr[0]}:{sink.addr[1]}", "sent": sink.sent}
    if mat_out is not None:
        from ..tools.csvlog import read_log

        meta, cols = read_log(out)
        data["mat"] = str(write_mat(mat_out, meta, cols))
    if args.plot:
        from ..tools.plot import plot_log

        data["png"] = str(plot_log(out, Path(args.plot_out) if args.plot_out else None))
    text = (
        f"wrote {out}: {log.frames} frames in {elapsed:.1f} s at {stream.rate_hz:g} Hz, "
        f"{log.gaps} gaps, {log.dropped} host drops"
    )
    if "png" in data:
        text += f"; plot {data['png']}"
    if "mat" in data:
        text += f"; MATLAB {data['mat']}"
    if "plotjuggler" in data:
        text += (
            f"; {sink.sent if sink else 0} frames to PlotJuggler at {data['plotjuggler']['target']}"
        )
    text += f" (ended: {ended})\n" + _left_text(mode)
    emit(args, data, text)
    return EXIT_OK


def cmd_monitor(args: argparse.Namespace) -> int:
    from ..tools.plot import mode_summary

    if args.duration is not None and args.duration <= 0:
        raise UsageError("--duration must be positive (leave it out to watch until Ctrl-C)")
    check_rate(args.rate)
    sink = UdpJsonSink(args.plotjuggler) if args.plotjuggler else None
    tty = sys.stdout.isatty() and not args.lines
    every_s = args.every if args.every is not None else (0.2 if tty else 0.5)
    shown = 0
    with connect(args) as rig:
        params = rig.params()
        values = {p.name: p.value for p in params}
        cal = OutputCalibration.from_params(params)
        port = rig.transport.port
        header = f"meeso monitor  {port}  {mode_summary(values.get('mode', '?'), values)}"
        if not tty:
            print(header)
        stream = rig.stream(args.rate, duration_s=args.duration)
        old_handler = _install_sigint(lambda *_: stream.request_stop())
        t0 = time.monotonic()
        next_draw = t0
        try:
            for frame in stream:
                now = time.monotonic()
                v_out = cal.volts(frame.dac_code)
                if sink is not None:
                    sink.send(frame_record(frame, now - t0, v_out))
                if now >= next_draw:
                    next_draw = now + every_s
                    shown += 1
                    if tty:
                        sys.stdout.write(
                            "\x1b[H\x1b[J" + monitor_screen(frame, v_out, header) + "\n"
                        )
                    else:
                        print(monitor_line(frame, v_out))
                    sys.stdout.flush()
        except KeyboardInterrupt:
            pass
        finally:
            _restore_sigint(old_handler)
            stream.close()
            mode = _mode_left(rig)
    if sink is not None:
        sink.close()
    tail = (
        f"; {sink.sent} frames sent to PlotJuggler at {sink.addr[0]}:{sink.addr[1]}" if sink else ""
    )
    print(f"monitor ended after {stream.frames} frames{tail}\n{_left_text(mode)}")
    return EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    from ..tools.plot import plot_file

    png = plot_file(Path(args.file), Path(args.out) if args.out else None)
    emit(args, {"png": str(png)}, f"wrote {png}")
    return EXIT_OK


def add_parsers(sub: argparse._SubParsersAction[Any], common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "stream",
        parents=[common],
        help="record telemetry to a CSV file",
        description="Records telemetry frames with host and device time; Ctrl-C stops and "
        "leaves a complete file (header, whole rows, summary).",
    )
    p.add_argument("--duration", type=float, metavar="S", help="seconds (default: until Ctrl-C)")
    p.add_argument("--rate", type=float, default=1000.0, metavar="HZ", help="frames/s (<= 1000)")
    p.add_argument(
        "--out",
        required=True,
        metavar="FILE.csv",
        help="CSV file to write; FILE.mat writes MATLAB (scipy.io) with FILE.csv beside it",
    )
    p.add_argument("--plot", action="store_true", help="also write a PNG plot afterwards")
    p.add_argument("--plot-out", metavar="PNG", help="PNG path (default: FILE.png)")
    p.add_argument(
        "--plotjuggler",
        metavar="HOST:PORT",
        help="also send each frame to PlotJuggler (UDP server, JSON; timestamp field t_s)",
    )
    p.set_defaults(func=cmd_stream)

    p = sub.add_parser(
        "monitor",
        parents=[common],
        help="live terminal view: magnet angle, field, volts, lock, faults (works over SSH)",
        description="Streams telemetry and redraws one screen (a line per update when the "
        "output is not a terminal). Ctrl-C ends it; the law keeps running.",
    )
    p.add_argument("--duration", type=float, metavar="S", help="seconds (default: until Ctrl-C)")
    p.add_argument("--rate", type=float, default=50.0, metavar="HZ", help="frames/s (default 50)")
    p.add_argument("--every", type=float, metavar="S", help="seconds between redraws")
    p.add_argument("--lines", action="store_true", help="a line per update, no full-screen view")
    p.add_argument(
        "--plotjuggler", metavar="HOST:PORT", help="also send each frame to PlotJuggler over UDP"
    )
    p.set_defaults(func=cmd_monitor)

    p = sub.add_parser(
        "plot",
        parents=[common],
        help="plot a telemetry CSV (meeso stream) or a simulator trace.csv (bench run) to PNG",
    )
    p.add_argument("file", metavar="FILE.csv", help="a `meeso stream` CSV or a trace.csv")
    p.add_argument("--out", metavar="PNG", help="default: FILE.png")
    p.set_defaults(func=cmd_plot)
