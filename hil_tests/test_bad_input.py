"""Garbage, oversized lines and floods of commands: coded errors, no state change,
no missed ticks.

State = every parameter (`params`/`param i`) plus the mode and the output code,
compared before and after. "No missed ticks" = in the 1 kHz telemetry running
meanwhile, device ticks advance exactly with seq (tick gap == seq gap), no
overruns, and every seq gap is a drop the device counted.
"""

from __future__ import annotations

import itertools
import random

import pytest
from meeso import ErrorReply, Reply, Rig
from meeso.device.protocol import with_crc

from .support.dut import Dut

# body -> the error codes docs/protocol.md allows for it
BAD: list[tuple[bytes, set[int]]] = [
    (b"frobnicate", {1}),
    (b"set no.such.param 1", {1}),
    (b"get", {2}),
    (b"dc abc", {2}),
    (b"dc 1.5 2.5", {2}),
    (b"sine amplitude_v=5", {3}),
    (b"square duty=1.5", {3}),
    (b"delay samples=0", {3}),
    (b"delay samples=2.5", {2}),
    (b"set dc.voltage_v 3.5", {3}),
    (b"set dc.voltage_v nan", {2, 3}),
    (b"set mode banana", {2, 3}),
    (b"set out.limit_v 9", {3}),
    (b"set out.cal_code_b 4000", {8}),  # read-only: outcal writes all four
    (b"outcal 0 -3 0 3", {3}),  # degenerate: code_a == code_b
    (b"outcal 0 -3 4095", {2}),
    (b"set sensor.dig_filt 0", {3}),  # (osr 0, dig_filt 0) is illegal
    (b"set tele.rate_hz -1", {2, 3}),
    (b"param 9999", {2, 3}),
    (b"stream 5000", {3}),
    (b"sine amplitude_v=1 phase_deg=720", {3}),
]


def snapshot(rig: Rig) -> dict[str, object]:
    state: dict[str, object] = {p.name: p.value for p in rig.params()}
    st = rig.status()
    state["status.mode"] = st.mode
    state["status.dac_code"] = st.dac_code
    return state


def send_raw(rig: Rig, req_id: str, line: bytes, timeout_s: float = 2.0) -> Reply | ErrorReply:
    box = rig.transport.expect(req_id)
    try:
        rig.transport.write(line)
        reply = rig.transport.wait(box, timeout_s)
    finally:
        rig.transport.forget(req_id)
    assert reply is not None, f"no reply to {line[:60]!r}"
    return reply


def _setup(dut: Dut) -> dict[str, object]:
    dut.rig.dc(1.25)
    dut.wait_ticks(2)
    return snapshot(dut.rig)


def test_invalid_commands_get_coded_errors_and_change_nothing(dut: Dut) -> None:
    before = _setup(dut)
    for i, (body, codes) in enumerate(BAD):
        req_id = f"b{i}"
        line = with_crc(f"@{req_id} {body.decode()}").encode() + b"\n"
        reply = send_raw(dut.rig, req_id, line)
        assert isinstance(reply, ErrorReply), f"{body!r} was accepted: {reply}"
        assert reply.code in codes, f"{body!r}: {reply.code} {reply.name} {reply.detail}"
        assert reply.detail, f"{body!r}: an error must say what was wrong"
    assert snapshot(dut.rig) == before


def test_crc_errors_and_oversized_lines(dut: Dut) -> None:
    before = _setup(dut)
    reply = send_raw(dut.rig, "c1", b"@c1 dc 3*0000\n")
    assert isinstance(reply, ErrorReply) and reply.code == 6
    long_line = b"@c2 set dc.voltage_v " + b"1" * 200 + b"\n"
    stray: list[Reply | ErrorReply] = []  # replies no request is waiting for
    dut.rig.transport.stray_reply_callbacks.append(stray.append)
    dut.rig.transport.write(long_line)
    dut.rig.ping()  # answered after the long line's reply: lines are answered in order
    codes = [(r.code if isinstance(r, ErrorReply) else "ok") for r in stray]
    assert codes == [7], f"a too-long line must get exactly one E_TOOLONG, got {codes}"
    assert snapshot(dut.rig) == before


def test_garbage_bytes_resync_within_one_line(dut: Dut) -> None:
    before = _setup(dut)
    rnd = random.Random(1234)
    for _ in range(20):
        junk = bytes(rnd.randrange(256) for _ in range(rnd.randrange(1, 100)))
        junk = junk.replace(b"\n", b"").replace(b"\r", b"")
        dut.rig.transport.write(junk + b"\n")
        assert dut.rig.ping() >= 0  # the next line is understood
    dut.rig.transport.write(b"\x00\xff\x1b[2J*FFFF @@@ ok err T ! \r")
    assert dut.rig.ping() >= 0
    assert snapshot(dut.rig) == before


@pytest.mark.parametrize("n_commands", [400])
def test_flood_of_commands_during_telemetry(dut: Dut, n_commands: int) -> None:
    before = _setup(dut)
    start = dut.rig.status()
    rnd = random.Random(99)
    boxes = {}
    lines = []
    for i in range(n_commands):
        body, _ = BAD[rnd.randrange(len(BAD))]
        req_id = f"f{i}"
        boxes[req_id] = dut.rig.transport.expect(req_id)
        lines.append(with_crc(f"@{req_id} {body.decode()}").encode() + b"\n")
    with dut.rig.stream(1000, duration_s=20.0) as stream:
        it = iter(stream)
        frames = [next(it) for _ in range(50)]
        dut.rig.transport.write(b"".join(lines))  # all at once, no waiting
        replies = {}
        for req_id, box in boxes.items():
            replies[req_id] = dut.rig.transport.wait(box, 10.0)
            dut.rig.transport.forget(req_id)
        frames += [next(it) for _ in range(200)]
        gaps = stream.gaps
    missing = [k for k, r in replies.items() if r is None]
    assert not missing, f"{len(missing)} of {n_commands} commands got no reply"
    assert all(isinstance(r, ErrorReply) and r.code in (1, 2, 3, 8) for r in replies.values())
    end = dut.rig.status()
    for a, b in itertools.pairwise(frames):
        assert b.tick - a.tick == b.seq - a.seq, f"ticks missed between frames {a} and {b}"
    assert end.overruns == start.overruns == 0
    assert gaps <= end.tele_drops - start.tele_drops, "frames lost without a counted drop"
    print(
        f"\nflood of {n_commands}: all answered; frames {len(frames)}, gaps {gaps}, "
        f"drops {end.tele_drops - start.tele_drops}, rx_drops {end.rx_drops}"
    )
    assert snapshot(dut.rig) == before
