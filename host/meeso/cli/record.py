"""`stream` (telemetry to CSV) and `plot` (CSV to PNG)."""

from __future__ import annotations

import argparse
import signal
import threading
import time
from pathlib import Path
from typing import Any

from ..csvlog import CsvLog
from ..errors import UsageError
from .common import EXIT_OK, Progress, connect, emit


def _install_sigint(handler: Any) -> Any:
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGINT, handler)


def _restore_sigint(old: Any) -> None:
    if old is not None:
        signal.signal(signal.SIGINT, old)


def _notes(log: CsvLog, notes: list[str], progress: Progress, host_t_s: float) -> None:
    while notes:
        note = notes.pop(0)
        log.note(f"{note} (noticed at host_t_s={host_t_s:.3f})")
        progress(note)


def cmd_stream(args: argparse.Namespace) -> int:
    if args.duration is not None and args.duration <= 0:
        raise UsageError("--duration must be positive (leave it out to record until Ctrl-C)")
    if not 0 < args.rate <= 1000:
        raise UsageError("--rate must be in (0, 1000] Hz")
    out = Path(args.out)
    progress = Progress(args)
    interrupted = False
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
            out, identity=ident, params=params, rate_hz=stream.rate_hz, port=rig.transport.port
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
                if now >= next_report:
                    next_report = now + 1.0
                    progress(
                        f"streaming {now - t0:5.1f} s: {log.frames} frames, {log.gaps} gaps, "
                        f"{stream.host_drops} host drops"
                    )
        except KeyboardInterrupt:
            interrupted = True  # Ctrl-C ends a recording; the file is still complete
        finally:
            interrupted = interrupted or stream.stop_requested
            _restore_sigint(old_handler)
            stream.close()
            _notes(log, resets, progress, time.monotonic() - t0)
            log.close(dropped=stream.host_drops)
            progress.done()
    elapsed = time.monotonic() - t0
    data: dict[str, Any] = {
        "out": str(out),
        "frames": log.frames,
        "gaps": log.gaps,
        "dropped": log.dropped,
        "rate_hz": stream.rate_hz,
        "seconds": elapsed,
        "interrupted": interrupted,
    }
    if args.plot:
        from ..plot import plot_log

        data["png"] = str(plot_log(out, Path(args.plot_out) if args.plot_out else None))
    text = (
        f"wrote {out}: {log.frames} frames in {elapsed:.1f} s at {stream.rate_hz:g} Hz, "
        f"{log.gaps} gaps, {log.dropped} host drops"
    )
    if "png" in data:
        text += f"; plot {data['png']}"
    emit(args, data, text)
    return EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    from ..plot import plot_file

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
    p.add_argument("--out", required=True, metavar="FILE.csv", help="CSV file to write")
    p.add_argument("--plot", action="store_true", help="also write a PNG plot afterwards")
    p.add_argument("--plot-out", metavar="PNG", help="PNG path (default: FILE.png)")
    p.set_defaults(func=cmd_stream)

    p = sub.add_parser(
        "plot",
        parents=[common],
        help="plot a telemetry CSV (meeso stream) or a simulator trace.csv (bench run) to PNG",
    )
    p.add_argument("file", metavar="FILE.csv", help="a `meeso stream` CSV or a trace.csv")
    p.add_argument("--out", metavar="PNG", help="default: FILE.png")
    p.set_defaults(func=cmd_plot)
