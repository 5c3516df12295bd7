"""meeso.connect() is safe by default when its client goes (docs/safety.md): a `with`
block that ends, raises or is interrupted leaves the output OFF and the telemetry off;
a killed client leaves it OFF through the host timeout the session armed;
keep_running=True changes nothing on the device."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time

import meeso
import pytest
from meeso.vbench import VirtualBench


def _state(port: str) -> dict[str, object]:
    with meeso.connect(port, keep_running=True) as rig:
        return {n: rig.get(n) for n in ("mode", "tele.rate_hz", "sup.host_timeout_ms")}


def test_leaving_the_with_block_turns_output_and_telemetry_off(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        assert rig.get("sup.host_timeout_ms") == 1000  # armed while the session is open
        rig.square(amplitude_v=3.0, phase_deg=270)
        for _frame in rig.stream(rate_hz=100, duration_s=0.2):
            pass
        rig.request("stream 100")  # telemetry left on by the script
    assert _state(bench.port) == {"mode": "off", "tele.rate_hz": 0, "sup.host_timeout_ms": 0}


def test_an_exception_in_the_block_still_turns_it_off(bench: VirtualBench) -> None:
    with pytest.raises(ZeroDivisionError), meeso.connect(bench.port) as rig:
        rig.dc(2.0)
        _ = 1 / 0
    assert _state(bench.port)["mode"] == "off"


def test_keep_running_leaves_the_law_and_the_timeout_alone(bench: VirtualBench) -> None:
    with meeso.connect(bench.port, keep_running=True) as rig:
        rig.set("sup.host_timeout_ms", 0)
        rig.dc(1.5)
    assert _state(bench.port) == {"mode": "dc", "tele.rate_hz": 0, "sup.host_timeout_ms": 0}


def test_a_timeout_the_device_already_had_is_kept(bench: VirtualBench) -> None:
    with meeso.connect(bench.port, keep_running=True) as rig:
        rig.set("sup.host_timeout_ms", 5000)
    with meeso.connect(bench.port) as rig:
        assert rig.get("sup.host_timeout_ms") == 5000
        rig.dc(1.0)
    assert _state(bench.port) == {"mode": "off", "tele.rate_hz": 0, "sup.host_timeout_ms": 5000}


def test_a_killed_client_leaves_the_rig_off_within_the_armed_timeout(bench: VirtualBench) -> None:
    script = textwrap.dedent(
        f"""
        import os, signal, time, meeso
        rig = meeso.connect({bench.port!r})
        rig.dc(2.5)
        rig.request("stream 1000")
        time.sleep(1.5)  # longer than the timeout: the keepalive keeps it on
        print(rig.get("mode"), flush=True)
        os.kill(os.getpid(), signal.SIGKILL)  # no with-exit, no close()
        """
    )
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert r.returncode == -9, r.stderr
    assert r.stdout.strip() == "dc"  # it was still driving while the client lived
    t_killed = time.monotonic()
    deadline = t_killed + 5.0
    while bench.state().mode != 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    off_after_s = time.monotonic() - t_killed
    assert bench.state().mode == 0, "the rig still drives after its client was killed"
    print(f"OFF {off_after_s:.2f} s after the client was killed (armed timeout 1.0 s)")
    assert off_after_s < 2.0
    st = _state(bench.port)
    assert st["mode"] == "off" and st["tele.rate_hz"] == 0  # 1 kHz telemetry stopped too
