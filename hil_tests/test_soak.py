"""Soak: 1 kHz telemetry for --soak-duration seconds (default 30; `make soak
DURATION=...` for long runs) while commands keep arriving (one every 50
frames: mode changes, set/get, status, ping).

Prints frames, seq gaps, drops (device-counted and host-side), undetected loss,
tick overruns and the largest tick time reported in telemetry (`tick_us`; the
native bench has no cycle counter and reports 0, a Due reports its DWT count).
Undetected loss = frames missing that neither a seq gap nor a counted drop
explains: (a) consecutive frames whose tick advanced more than their seq (a
frame lost without its seq), (b) seq gaps beyond the device's tele_drops plus
the host's own queue drops. Asserts 0 undetected and 0 overruns.
"""

from __future__ import annotations

import itertools
import time

import pytest

from .support.dut import Dut

COMMAND_EVERY = 50  # frames


def _commands(energise: bool) -> itertools.cycle[str]:
    energised = ["dc 1.5", "square amplitude_v=3 phase_deg=270", "sine amplitude_v=2", "delay"]
    quiet = ["set sine.phase_deg 45", "get mode", "status", "ping", "set square.duty 0.4"]
    quiet += ["get square.duty", "param 7", "set phase.latency_ms 2.5", "off"]
    mix = [c for pair in itertools.zip_longest(energised if energise else [], quiet) for c in pair]
    return itertools.cycle([c for c in mix if c])


def test_soak_1khz_telemetry_while_commanding(dut: Dut, request: pytest.FixtureRequest) -> None:
    duration_s = float(request.config.getoption("--soak-duration"))
    energise = "ipmc" in dut.fixtures
    dut.apply_geometry_calibration()
    start = dut.rig.status()
    commands = _commands(energise)
    sent = 0
    frames = 0
    undetected_ticks = 0
    max_tick_us = 0
    overrun_frames = 0
    first_seq = last_seq = last_tick = None
    t0 = time.monotonic()
    with dut.rig.stream(1000, duration_s=duration_s) as stream:
        assert stream.rate_hz == 1000, f"the link gave {stream.rate_hz} Hz, not 1 kHz"
        for frame in stream:
            frames += 1
            if last_seq is not None and last_tick is not None:
                d_seq, d_tick = frame.seq - last_seq, frame.tick - last_tick
                if d_tick > d_seq:
                    undetected_ticks += d_tick - d_seq
            if first_seq is None:
                first_seq = frame.seq
            last_seq, last_tick = frame.seq, frame.tick
            max_tick_us = max(max_tick_us, frame.tick_us)
            overrun_frames += 1 if frame.faults & 0x40 else 0
            if frames % COMMAND_EVERY == 0:
                dut.rig.request(next(commands))
                sent += 1
        gaps, host_drops, restarts = stream.gaps, stream.host_drops, stream.seq_restarts
    wall_s = time.monotonic() - t0
    end = dut.rig.status()
    device_drops = end.tele_drops - start.tele_drops
    unexplained_gaps = max(0, gaps - device_drops - host_drops)
    undetected = undetected_ticks + unexplained_gaps
    overruns = end.overruns - start.overruns
    bench = dut.bench
    extra = (
        f", bench late batches {bench.late_batches}, bench skipped ticks {bench.skipped_ticks}"
        if bench is not None
        else ""
    )
    print(
        f"\nsoak {duration_s:g} s ({wall_s:.1f} s wall): frames {frames}, seq gaps {gaps}, "
        f"drops device {device_drops} host {host_drops}, undetected {undetected}, "
        f"overruns {overruns}, max tick_us {max_tick_us}, commands {sent}, "
        f"seq restarts {restarts}{extra}"
    )
    assert frames > 0.9 * duration_s * 1000, "far fewer frames than 1 kHz"
    assert restarts == 0, "the device reset during the soak"
    assert undetected == 0
    assert overruns == 0 and overrun_frames == 0
    assert sent >= frames // COMMAND_EVERY
