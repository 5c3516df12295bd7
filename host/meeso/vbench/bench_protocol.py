"""`python -m meeso.vbench.bench_protocol` (make bench): protocol round trip and host CPU.

Starts the virtual bench in its own process (so only the receiver is
measured), then over its pty: the round trip of ~500 `ping`s (median, p95),
and the CPU share of this process (time.process_time / wall) while it receives
1 kHz telemetry for ~5 s. Figures are printed; targets: median <= 2 ms, CPU < 10 %.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import time

from ..device.connect import connect
from . import spawn_bench_process


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    k = min(len(ordered) - 1, max(0, round(q * (len(ordered) - 1))))
    return ordered[k]


def _proc_cpu_s(pid: int) -> float | None:
    """utime + stime of another process (Linux /proc), for the bench server's share."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m meeso.vbench.bench_protocol", description=__doc__)
    ap.add_argument("--pings", type=int, default=500)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    args = ap.parse_args(argv)

    proc, port = spawn_bench_process(seed=9)
    try:
        with connect(port) as rig:
            ident = rig.identify()
            for _ in range(20):  # warm up: caches, the bench's first batches
                rig.ping()
            rtts = []
            for _ in range(args.pings):
                t0 = time.perf_counter()
                rig.ping()
                rtts.append((time.perf_counter() - t0) * 1000.0)

            server0 = _proc_cpu_s(proc.pid)
            cpu0, wall0 = time.process_time(), time.monotonic()
            with rig.stream(args.rate, duration_s=args.seconds) as frames:
                count = sum(1 for _ in frames)
            cpu = time.process_time() - cpu0
            wall = time.monotonic() - wall0
            server1 = _proc_cpu_s(proc.pid)
            stream_rate = frames.rate_hz
            gaps, host_drops = frames.gaps, frames.host_drops
            status = rig.status()
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=10)

    median = statistics.median(rtts)
    p95 = _percentile(rtts, 0.95)
    share = 100.0 * cpu / wall
    print(f"meeso protocol bench (virtual bench on {port}, fw {ident.fw} build {ident.build})")
    print(
        f"  ping round trip over {len(rtts)}: median {median:.3f} ms, p95 {p95:.3f} ms, "
        f"max {max(rtts):.3f} ms  (target median <= 2 ms: {'ok' if median <= 2 else 'MISSED'})"
    )
    print(
        f"  telemetry {stream_rate:g} Hz for {wall:.2f} s: {count} frames "
        f"({count / wall:.0f}/s), {gaps} seq gaps, {host_drops} host drops, "
        f"device tele_drops {status.tele_drops}"
    )
    print(
        f"  receiver CPU: {cpu:.3f} s of {wall:.2f} s = {share:.1f} %  "
        f"(target < 10 %: {'ok' if share < 10 else 'MISSED'})"
    )
    if server0 is not None and server1 is not None:
        print(
            f"  bench server CPU meanwhile (not a target): {100 * (server1 - server0) / wall:.1f} %"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
