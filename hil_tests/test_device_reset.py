"""Device reset mid-session: the host notices (new boot id in the `! boot`
banner) and, with reapply=True, re-sends what it had set, in order; the
firmware itself reboots OFF at the 0 V code. Mid-stream, the stream resumes
(seq restarts are counted, not mistaken for loss).
Time base: the bench's state read atomically with the reset (on the bench
thread), then the host's view over the pty.
"""

from __future__ import annotations

import time

import meeso
import pytest

from .conftest import DutFactory


def _wait_for(cond: object, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():  # type: ignore[operator]
            return True
        time.sleep(0.01)
    return False


@pytest.mark.bench_only("device-reset")
def test_reset_is_noticed_and_config_reapplied(dut_factory: DutFactory) -> None:
    seen: list[tuple[str | None, str]] = []

    def on_reset(rig: meeso.Rig, old: str | None, new: str) -> None:
        seen.append((old, new))

    dut = dut_factory(reapply=True, on_reset=on_reset)
    bench = dut.require_bench("device-reset")
    rig = dut.rig
    old_boot = rig.boot_id
    rig.set("phase.latency_ms", 5.0)
    rig.set("sup.stale_limit_ms", 40)
    rig.square(amplitude_v=2.0, phase_deg=90.0, duty=0.3)

    def press_reset() -> tuple[int, int, int]:
        bench.fw.reset()
        st = bench.fw.get_state()
        return st.mode, st.dac_code, st.tick

    mode, code, tick = bench.call(press_reset)
    assert (mode, code, tick) == (0, 2048, 0), "the firmware must reboot OFF at the 0 V code"

    assert _wait_for(lambda: rig.device_resets == 1), "the host did not notice the reset"
    assert rig.wait_reapplied(5.0)
    assert seen and seen[0][0] == old_boot and seen[0][1] != old_boot
    assert rig.boot_id == seen[0][1] == rig.identify().boot
    assert rig.reapply_errors == []
    assert rig.get("mode") == "square"
    assert rig.get("square.amplitude_v") == pytest.approx(2.0)
    assert rig.get("square.phase_deg") == pytest.approx(90.0)
    assert rig.get("square.duty") == pytest.approx(0.3)
    assert rig.get("phase.latency_ms") == pytest.approx(5.0)
    assert rig.get("sup.stale_limit_ms") == 40
    assert rig.device_resets == 1  # the `id` above saw the same (new) boot id


@pytest.mark.bench_only("device-reset")
def test_reset_mid_stream_resumes_the_stream(dut_factory: DutFactory) -> None:
    dut = dut_factory(reapply=True)
    bench = dut.require_bench("device-reset")
    dut.rig.dc(1.5)
    with dut.rig.stream(1000, duration_s=8.0) as stream:
        it = iter(stream)
        before = [next(it) for _ in range(200)]
        bench.reset_device()
        after: list[meeso.TelemetryFrame] = []
        last_seq = before[-1].seq
        for frame in it:
            if after or frame.seq < last_seq:  # seq restarted: the new boot's frames
                after.append(frame)
            last_seq = frame.seq
            if len(after) >= 200:
                break
        restarts = stream.seq_restarts
    assert len(after) == 200, "the stream did not resume after the reset"
    assert restarts >= 1
    assert dut.rig.device_resets == 1
    # after the reapply the DC output is back, from a fresh boot
    assert abs(after[-1].v_cmd_v - 1.5) < 0.002
    assert after[0].seq < before[-1].seq
