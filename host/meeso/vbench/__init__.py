"""The virtual bench: a native firmware in real time behind a pseudo-terminal.

One tick of simulated time per millisecond of wall clock (caught up in small
batches when the OS was late); host commands are answered as soon as they
arrive through `meeso_native_service`, without waiting for a tick. The host
CLI opens the pty's slave path exactly as it would open /dev/ttyACM0.

In-process (tests): `VirtualBench(...).start()`, then `bench.port`, and the
control API (`inject_fault`, `reset_device`, `magnet_angle_rad`, `state`).
As a process (`meeso bench`, `python -m meeso.vbench`): the same control API
over a JSON-lines unix socket (`--control PATH`, client: `BenchClient`).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import pty
import queue
import select
import signal
import socket
import subprocess
import sys
import threading
import time
import tty
from collections.abc import Callable
from concurrent.futures import Future
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from ..device.protocol import format_value
from ..native import NativeFirmware, NativeState
from .field_sources import (
    FieldSource,
    FieldTuple,
    SteeredMagnet,
    as_source,
    calibration_params,
    load_source,
)

T = TypeVar("T")
TICK_S = 0.001
MAX_BATCH = 20  # ticks per catch-up step: small, so commands are never held long
MAX_LAG_TICKS = 500  # further behind than this (process stopped?): skip, count it


class VirtualBench:
    def __init__(
        self,
        field: FieldSource | Callable[[float], FieldTuple] | None = None,
        *,
        seed: int = 1,
        link_path: str | Path | None = None,
        noise_ut: float | None = None,
        lib_path: Path | None = None,
    ) -> None:
        self.source = as_source(field)
        self.fw = NativeFirmware(seed, lib_path=lib_path)
        if noise_ut is not None:
            self.fw.set_noise_ut(noise_ut)
        self._master, self._slave = pty.openpty()
        tty.setraw(self._slave)  # no echo, no line discipline: bytes pass unchanged
        os.set_blocking(self._master, False)
        self.pty_path = os.ttyname(self._slave)
        self.link_path = Path(link_path) if link_path else None
        if self.link_path is not None:
            with contextlib.suppress(FileNotFoundError):
                self.link_path.unlink()
            self.link_path.symlink_to(self.pty_path)
        self.ticks = 0
        self._boot_tick = 0  # bench tick at which the device's tick count was 0
        self.skipped_ticks = 0
        self.late_batches = 0
        self._rx_pending = b""
        self._tx_pending = b""
        self._calls: queue.SimpleQueue[tuple[Callable[[], Any], Future[Any]]] = queue.SimpleQueue()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.error: BaseException | None = None
        self._running = False
        self._loop_ident: int | None = None

    def configure(self, params: dict[str, float | int | str]) -> None:
        """Set parameters through the serial protocol, as a host would (before start()).
        A refused value raises the device's error (a DeviceError subclass)."""
        if self._running:
            raise RuntimeError("configure() before start(); afterwards use a Rig")
        for name, value in params.items():
            self.fw.request(f"set {name} {format_value(value)}")
            self.fw.step(1)  # let the tick adopt it
        self.fw.tx_read(1 << 16)  # those replies were ours, not the host's
        self.ticks = self.fw.get_state().tick  # keep the true angle on the device's clock
        self._boot_tick = 0

    def calibrate_from_source(self) -> bool:
        """Load the field source's geometric calibration (cal.*), if it has one."""
        params = calibration_params(self.source)
        if params is None:
            return False
        self.configure(dict(params))
        return True

    @property
    def port(self) -> str:
        return str(self.link_path) if self.link_path is not None else self.pty_path

    # ------------------------------------------------------------ control ---
    def call(self, fn: Callable[[], T], timeout_s: float = 5.0) -> T:
        """Run fn on the bench thread (the firmware is single-threaded)."""
        if not self._running or threading.get_ident() == self._loop_ident:
            return fn()
        fut: Future[T] = Future()
        self._calls.put((fn, fut))
        return fut.result(timeout=timeout_s)

    def inject_fault(self, fault: int | str, active: bool = True) -> None:
        self.call(lambda: self.fw.inject_fault(fault, active))

    def reset_device(self) -> None:
        """Press the reset button: a new boot id and banner follow. The magnet
        keeps turning; the device's tick count starts again from 0."""

        def press() -> None:
            self.fw.reset()
            self._boot_tick = self.ticks - self.fw.get_state().tick

        self.call(press)

    def set_magnet(
        self, hz: float | None = None, angle_deg: float | None = None
    ) -> dict[str, float]:
        """Stop, hold at an angle or re-time the magnet now (a SteeredMagnet source only)."""
        steer = self.source
        if not isinstance(steer, SteeredMagnet):
            raise RuntimeError("this bench's magnet cannot be steered (start it with meeso bench)")

        def apply() -> dict[str, float]:
            steer.set(self.sim_time_s, hz=hz, angle_deg=angle_deg)
            return {"hz": steer.hz, "angle_deg": steer.angle_deg(self.sim_time_s)}

        return self.call(apply)

    def state(self) -> NativeState:
        return self.call(self.fw.get_state)

    def ipmc_volts(self) -> float:
        """The output chain model's volts at the IPMC terminals now (the loopback's truth)."""
        return self.call(self.fw.ipmc_volts)

    @property
    def sim_time_s(self) -> float:
        return self.ticks * TICK_S

    def magnet_angle_rad(self, t_s: float | None = None) -> float:
        """The true magnet angle (unwrapped) at t_s, default: now in simulated time."""
        return self.source.magnet_angle_rad(self.sim_time_s if t_s is None else t_s)

    def magnet_angle_at_tick(self, device_tick: int) -> float:
        """The true magnet angle at a tick the device reported (status, telemetry),
        also after a device reset restarted its tick count."""
        return self.source.magnet_angle_rad((self._boot_tick + device_tick) * TICK_S)

    # --------------------------------------------------------------- loop ---
    def start(self) -> VirtualBench:
        self._thread = threading.Thread(target=self._run_guarded, name="meeso-vbench", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None and threading.current_thread() is not self._thread:
            self._thread.join(timeout=2.0)
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        if self.link_path is not None:
            with contextlib.suppress(OSError):
                if self.link_path.is_symlink():
                    self.link_path.unlink()
        self.fw.destroy()

    def __enter__(self) -> VirtualBench:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def run_forever(self) -> None:
        self._run_guarded()

    def _run_guarded(self) -> None:
        self._loop_ident = threading.get_ident()
        self._running = True
        try:
            self._loop()
        except BaseException as exc:  # keep it for the test that started us
            self.error = exc
            raise
        finally:
            self._running = False
            self._drain_calls()

    def _drain_calls(self) -> None:
        while True:
            try:
                fn, fut = self._calls.get_nowait()
            except queue.Empty:
                return
            try:
                fut.set_result(fn())
            except BaseException as exc:
                fut.set_exception(exc)

    def _advance(self, n: int) -> None:
        t0 = self.ticks
        field = np.empty((n, 3), dtype=np.float32)
        for i in range(n):
            # the field at the end of each tick, where the firmware samples it
            field[i] = self.source.field_at((t0 + i + 1) * TICK_S)
        self.fw.run(field, want_dac=False, want_v_cmd=False)
        self.ticks += n

    def _pump(self) -> None:
        """Move host bytes in, answer them, move device bytes out."""
        try:
            data = os.read(self._master, 65536)
        except (BlockingIOError, InterruptedError):
            data = b""
        except OSError:  # EIO while no client has the slave open: nothing to read
            data = b""
        if data:
            self._rx_pending += data
        for _ in range(8):
            if self._rx_pending:
                # The Due's native USB port is flow controlled: bytes that do
                # not fit wait with the host (here) instead of being offered
                # and dropped, so rx_drops counts only bytes really lost.
                took = self.fw.rx_write_fitting(self._rx_pending)
                self._rx_pending = self._rx_pending[took:]
            self.fw.service()
            if not self._rx_pending:
                break
        if not self._tx_pending:
            self._tx_pending = self.fw.tx_read(16384)
        if self._tx_pending:
            try:
                sent = os.write(self._master, self._tx_pending)
                self._tx_pending = self._tx_pending[sent:]
            except (BlockingIOError, InterruptedError):
                pass  # host not reading: the firmware's TX fills and drops telemetry
            except OSError:
                self._tx_pending = b""

    def _loop(self) -> None:
        start = time.monotonic()
        base_ticks = self.ticks
        while not self._stop.is_set():
            self._drain_calls()
            self._pump()
            due = base_ticks + int((time.monotonic() - start) / TICK_S) - self.ticks
            if due > MAX_LAG_TICKS:
                self.skipped_ticks += due - MAX_BATCH
                base_ticks -= due - MAX_BATCH
                due = MAX_BATCH
            if due > 0:
                if due > MAX_BATCH:
                    self.late_batches += 1
                self._advance(min(due, MAX_BATCH))
                self._pump()
                continue
            next_tick = start + (self.ticks - base_ticks + 1) * TICK_S
            wait = max(0.0, next_tick - time.monotonic())
            wfds = [self._master] if self._tx_pending else []
            with contextlib.suppress(InterruptedError, OSError, ValueError):
                select.select([self._master], wfds, [], wait)


# ------------------------------------------------------ separate process ---
def _handle_control(bench: VirtualBench, request: dict[str, Any]) -> dict[str, Any]:
    cmd = request.get("cmd")
    if cmd == "angle":
        return {"ok": True, "t_s": bench.sim_time_s, "magnet_angle_rad": bench.magnet_angle_rad()}
    if cmd == "fault":
        bench.inject_fault(request["fault"], bool(request.get("active", True)))
        return {"ok": True}
    if cmd == "reset":
        bench.reset_device()
        return {"ok": True}
    if cmd == "state":
        return {"ok": True, "state": bench.state().__dict__}
    if cmd == "magnet":
        hz = request.get("hz")
        angle = request.get("angle_deg")
        got = bench.set_magnet(
            None if hz is None else float(hz), None if angle is None else float(angle)
        )
        return {"ok": True, **got}
    if cmd == "port":
        return {"ok": True, "port": bench.port}
    return {"ok": False, "error": f"unknown control command {cmd!r}"}


def serve_control(bench: VirtualBench, path: Path) -> threading.Thread:
    with contextlib.suppress(FileNotFoundError):
        path.unlink()
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(path))
    server.listen(4)

    def client(conn: socket.socket) -> None:
        with conn, conn.makefile("rwb") as f:
            for raw in f:
                try:
                    reply = _handle_control(bench, json.loads(raw))
                except Exception as exc:
                    reply = {"ok": False, "error": str(exc)}
                f.write((json.dumps(reply) + "\n").encode())
                f.flush()

    def accept() -> None:
        while True:
            conn, _ = server.accept()
            threading.Thread(target=client, args=(conn,), daemon=True).start()

    thread = threading.Thread(target=accept, name="meeso-vbench-control", daemon=True)
    thread.start()
    return thread


class BenchClient:
    """Client of a bench process's control socket."""

    def __init__(self, path: str | Path, timeout_s: float = 5.0) -> None:
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.settimeout(timeout_s)
        self._sock.connect(str(path))
        self._file = self._sock.makefile("rwb")

    def call(self, cmd: str, **kwargs: Any) -> dict[str, Any]:
        self._file.write((json.dumps({"cmd": cmd, **kwargs}) + "\n").encode())
        self._file.flush()
        reply: dict[str, Any] = json.loads(self._file.readline())
        if not reply.get("ok"):
            raise RuntimeError(reply.get("error", "bench control call failed"))
        return reply

    def inject_fault(self, fault: str, active: bool = True) -> None:
        self.call("fault", fault=fault, active=active)

    def reset_device(self) -> None:
        self.call("reset")

    def magnet_angle_rad(self) -> float:
        return float(self.call("angle")["magnet_angle_rad"])

    def close(self) -> None:
        self._file.close()
        self._sock.close()


def spawn_bench_process(
    *, control: Path | None = None, source: str = "dipole", seed: int = 1, calibrated: bool = False
) -> tuple[subprocess.Popen[str], str]:
    """Start `python -m meeso.vbench` and return (process, pty path)."""
    cmd = [sys.executable, "-m", "meeso.vbench", "--source", source, "--seed", str(seed)]
    if calibrated:
        cmd.append("--calibrated")
    if control is not None:
        cmd += ["--control", str(control)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    line = proc.stdout.readline()
    if not line.startswith("port="):
        proc.kill()
        raise RuntimeError(f"the bench process did not start: {line!r}")
    return proc, line.strip().split("=", 1)[1]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m meeso.vbench", description=__doc__)
    ap.add_argument("--link", help="also publish the pty as this stable symlink")
    ap.add_argument("--control", help="JSON-lines control socket path (faults, true angle)")
    ap.add_argument("--source", default="dipole", help="field source: dipole (default) or sim")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--calibrated", action="store_true", help=CALIBRATED_HELP)
    args = ap.parse_args(argv)
    return run_bench_process(
        args.source, args.seed, args.link, args.control, calibrated=args.calibrated
    )


CALIBRATED_HELP = "start with the field source's geometric cal.* loaded (else firmware defaults)"


def run_bench_process(
    source: str,
    seed: int,
    link: str | None,
    control: str | None,
    *,
    announce: bool = True,
    calibrated: bool = False,
    json_out: bool = False,
    magnet_hz: float | None = None,
    magnet_angle_deg: float | None = None,
) -> int:
    steered = SteeredMagnet(load_source(source), hz=magnet_hz)
    if magnet_angle_deg is not None:
        steered.set(0.0, angle_deg=magnet_angle_deg)
    bench = VirtualBench(steered, seed=seed, link_path=link)
    if calibrated and not bench.calibrate_from_source():
        print(f"note: the {source!r} field source has no calibration to load", file=sys.stderr)
    if control:
        serve_control(bench, Path(control))
    signal.signal(signal.SIGTERM, lambda *_: bench._stop.set())
    try:  # from the announcement on, a Ctrl-C stops the bench cleanly (link removed)
        if announce:  # the first stdout line: scripts wait for it (spawn_bench_process)
            text = json.dumps({"port": bench.port}) if json_out else f"port={bench.port}"
            print(text, flush=True)
        bench.run_forever()
    except KeyboardInterrupt:
        pass
    finally:
        bench.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
