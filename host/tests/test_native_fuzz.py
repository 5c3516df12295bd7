"""Random and garbled lines into the native firmware: no crash, and a rejected
command leaves every parameter and the mode unchanged."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st
from meeso.device.protocol import with_crc
from meeso.native import NativeFirmware

VALID = [
    "id",
    "status",
    "off",
    "dc 1.5",
    "dc -2",
    "sine amplitude_v=2 phase_deg=90 offset_v=0.5",
    "square amplitude_v=3 phase_deg=270 duty=0.5",
    "delay samples=250 amplitude_v=3",
    "params",
    "param 3",
    "get mode",
    "set sine.amplitude_v 2.5",
    "set delay.axis x",
    "outcal 100 -2.9 4000 2.95",
    "set sensor.osr 1",
    "set cal.w_xx 0.0007",
    "stream 0",
    "clear",
    "ping",
    "help",
    "loopback",
]
NAMES = [
    "mode", "dc.voltage_v", "sine.amplitude_v", "sine.phase_deg", "sine.offset_v",
    "square.amplitude_v", "square.phase_deg", "square.duty", "delay.samples",
    "delay.amplitude_v", "delay.axis", "delay.invert", "phase.latency_ms", "cal.offset_x_ut",
    "cal.w_xx", "cal.zero_rad", "out.cal_code_a", "out.cal_volts_a", "out.cal_code_b",
    "out.cal_volts_b", "out.limit_v", "sensor.address", "sensor.osr", "sensor.dig_filt",
    "sensor.range_ut", "sup.stale_limit_ms", "tele.rate_hz",
]  # fmt: skip
# Not sup.host_timeout_ms: a short one legitimately turns the output OFF between
# our lines (the device acting on host silence), which is no rejected command.
VALUES = ["0", "1", "-1", "3", "3.0001", "-3.5", "1e9", "nan", "inf", "x", "y", "", "0x10",
          "4096", "-0", "2000", "2001", "0.5", "1e-30", "999999999999", "--1", "1..2"]  # fmt: skip


class Device:
    """The native firmware driven line by line, as a host would over the link."""

    def __init__(self, seed: int = 11) -> None:
        self.fw = NativeFirmware(seed)
        self.fw.step(5)
        self.fw.tx_read(1 << 16)
        self.count = int(self.exchange(b"params\n").split("count=")[1].split("*")[0])

    def exchange(self, line: bytes, max_ticks: int = 30) -> str:
        """One line in, its reply line out ('' if the device sent none)."""
        sent = 0
        out = b""
        for _ in range(max_ticks):
            if sent < len(line):
                sent += self.fw.rx_write(line[sent:])
            self.fw.service()
            out += self.fw.tx_read(1 << 16)
            for raw in out.split(b"\n")[:-1]:
                text = raw.decode("ascii", "replace").strip()
                if text.startswith(("ok", "err", "@")):
                    if " err 4 E_BUSY" in text or text.startswith("err 4 E_BUSY"):
                        out = b""
                        sent = 0  # retry, as the host does
                        break
                    return text
            self.fw.step(1)
        return ""

    def snapshot(self) -> tuple[str, ...]:
        """Every parameter's value (the mode is parameter 0)."""
        values = []
        for i in range(self.count):
            reply = self.exchange(f"param {i}\n".encode())
            values.append(reply.split(" value=")[1].split("*")[0])
        return tuple(values)


def _garble(rng: random.Random, line: str) -> bytes:
    data = bytearray(line.encode())
    for _ in range(rng.randint(1, 3)):
        op = rng.randrange(3)
        pos = rng.randrange(len(data) + 1)
        if op == 0 and data:
            data[min(pos, len(data) - 1)] = rng.randrange(256)
        elif op == 1:
            data.insert(pos, rng.randrange(256))
        elif data:
            del data[min(pos, len(data) - 1)]
    return bytes(data)


def random_line(rng: random.Random) -> bytes:
    kind = rng.randrange(7)
    if kind == 0:
        body = bytes(rng.randrange(256) for _ in range(rng.randint(0, 150)))
    elif kind == 1:
        body = "".join(chr(rng.randint(32, 126)) for _ in range(rng.randint(0, 60))).encode()
    elif kind == 2:
        body = _garble(rng, rng.choice(VALID))
    elif kind == 3 and rng.randrange(4) == 0:
        body = ("outcal " + " ".join(rng.choice(VALUES) for _ in range(rng.randint(3, 5)))).encode()
    elif kind == 3:
        body = f"set {rng.choice(NAMES)} {rng.choice(VALUES)}".encode()
    elif kind == 4:
        mode = rng.choice(["sine", "square", "delay", "dc"])
        keys = ["amplitude_v", "phase_deg", "offset_v", "duty", "samples", "bogus"]
        args = " ".join(
            f"{rng.choice(keys)}={rng.choice(VALUES)}" for _ in range(rng.randint(0, 3))
        )
        body = f"{mode} {args}".encode()
    elif kind == 5:  # a valid line under a wrong CRC
        body = (with_crc(rng.choice(VALID))[:-4] + f"{rng.randrange(65536):04X}").encode()
    else:
        body = _garble(rng, with_crc(f"@{rng.randint(1, 999)} " + rng.choice(VALID)))
    body = body.replace(b"\n", b" ").replace(b"\r", b" ")
    return body + b"\n"


def _check_one(dev: Device, before: tuple[str, ...], line: bytes) -> tuple[str, ...]:
    reply = dev.exchange(line)
    st_ = dev.fw.get_state()
    assert abs(st_.v_cmd_v) <= 3.0, (line, st_)
    after = dev.snapshot()
    is_error = reply.startswith("err") or (reply.startswith("@") and " err " in reply[:14])
    if is_error or reply == "":
        assert after == before, f"rejected {line!r} ({reply!r}) changed the state"
    return after


def test_10000_random_or_garbled_lines_no_crash_no_change() -> None:
    rng = random.Random(20260)
    dev = Device()
    state = dev.snapshot()
    rejected = 0
    for _ in range(10_000):
        line = random_line(rng)
        new = _check_one(dev, state, line)
        rejected += new == state
        state = new
    assert rejected > 8000  # the generator mostly produces bad lines
    assert dev.exchange(b"ping\n").startswith("ok ping")  # and the device still answers


@settings(max_examples=150, deadline=None)
@given(st.binary(min_size=0, max_size=140), st.sampled_from(VALID))
def test_hypothesis_garbage_then_a_good_line(garbage: bytes, good: str) -> None:
    dev = _shared()
    before = dev.snapshot()
    line = garbage.replace(b"\n", b"").replace(b"\r", b"") + b"\n"
    _check_one(dev, before, line)
    # the next good line is understood: one bad line costs only itself
    reply = dev.exchange(with_crc(f"@77 {good}").encode() + b"\n")
    assert reply.startswith("@77 ok") or reply.startswith("@77 err"), reply


_DEV: Device | None = None


def _shared() -> Device:
    global _DEV
    if _DEV is None:
        _DEV = Device(seed=3)
    return _DEV
