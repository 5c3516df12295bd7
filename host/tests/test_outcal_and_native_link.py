"""The output calibration as one `outcal` (never four `set`s, also not when the
host re-applies after a reset), the native ABI's amplifier-enable line and
version check, and the bench's flow-controlled USB model (no rx_drops)."""

from __future__ import annotations

import os
import select
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any, cast

import meeso
import pytest
from meeso.device.rig import OUTPUT_CAL_NAMES, Rig
from meeso.errors import DeviceError, UsageError
from meeso.native import ABI_VERSION, NativeFirmware, NativeLibraryError, check_abi_version
from meeso.vbench import VirtualBench

CAL = dict(zip(OUTPUT_CAL_NAMES, (100, -2.9, 4000, 2.95), strict=True))
DEFAULT_CAL = dict(zip(OUTPUT_CAL_NAMES, (0, -3, 4095, 3), strict=True))


def _wait(cond: Any, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.01)
    return False


def _cal_on_device(rig: Rig) -> dict[str, Any]:
    return {name: rig.get(name) for name in OUTPUT_CAL_NAMES}


def test_output_calibration_is_one_command_and_applied(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        assert _cal_on_device(rig) == DEFAULT_CAL
        applied = rig.output_calibration(100, -2.9, 4000, 2.95)
        assert applied == CAL
        assert _cal_on_device(rig) == CAL
        assert rig.history == ["outcal 100 -2.9 4000 2.95"]
        # dc 0 now lands on the new map's 0 V code: 100 + 2.9 / (5.85 / 3900) = 2033.3
        rig.dc(0.0)
        assert _wait(lambda: rig.status().dac_code == 2033)


def test_set_of_one_point_is_refused_by_host_and_device(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        with pytest.raises(UsageError, match="output_calibration"):
            rig.set("out.cal_volts_a", -2.0)
        with pytest.raises(DeviceError) as exc:
            rig.request("set out.cal_volts_a -2")
        assert exc.value.name == "E_READONLY"
        assert "outcal <code_a> <volts_a> <code_b> <volts_b>" in str(exc.value)
        assert _cal_on_device(rig) == DEFAULT_CAL
        assert rig.history == []


def test_refused_outcal_changes_nothing_and_is_not_remembered(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        with pytest.raises(DeviceError) as exc:
            rig.output_calibration(0, 1.0, 4095, 2.0)  # 0 V unreachable
        assert exc.value.name == "E_RANGE"
        assert _cal_on_device(rig) == DEFAULT_CAL
        assert rig.history == []


def _sent_lines(rig: Rig) -> list[str]:
    """Wrap the transport's write to record request bodies (without @id and *crc)."""
    sent: list[str] = []
    write = rig.transport.write

    def spy(data: bytes) -> None:
        text = data.decode("ascii").strip()
        sent.append(text.split(" ", 1)[1].rsplit("*", 1)[0] if text.startswith("@") else text)
        write(data)

    rig.transport.write = spy  # type: ignore[method-assign]
    return sent


def test_reset_reapplies_the_calibration_through_outcal(bench: VirtualBench) -> None:
    with meeso.connect(bench.port, reapply=True) as rig:
        rig.output_calibration(100, -2.9, 4000, 2.95)
        rig.set("out.limit_v", 2.5)
        rig.dc(1.0)
        sent = _sent_lines(rig)
        bench.reset_device()
        assert _wait(lambda: rig.device_resets == 1)
        assert rig.wait_reapplied(5.0)
        assert rig.reapply_errors == []
        assert "outcal 100 -2.9 4000 2.95" in sent
        assert not any(s.startswith("set out.cal_") for s in sent), sent
        assert _cal_on_device(rig) == CAL
        assert rig.get("out.limit_v") == 2.5
        assert rig.get("mode") == "dc"


def test_adopt_then_reset_reapplies_the_calibration_through_outcal(bench: VirtualBench) -> None:
    # another host set it up earlier and left it running
    with meeso.connect(bench.port, keep_running=True) as setup:
        setup.output_calibration(100, -2.9, 4000, 2.95)
        setup.sine(amplitude_v=1.5)
    with meeso.connect(bench.port, reapply=True) as rig:
        rig.adopt(rig.params())
        history = rig.history
        assert history.count("outcal 100 -2.9 4000 2.95") == 1
        assert not any(h.startswith("set out.cal_") for h in history), history
        # in the table's order: after cal.*, before out.limit_v; the mode last
        assert history.index("set cal.zero_rad 0") < history.index("outcal 100 -2.9 4000 2.95")
        assert history.index("outcal 100 -2.9 4000 2.95") < history.index("set out.limit_v 3")
        assert history[-1] == "set mode sine"
        sent = _sent_lines(rig)
        bench.reset_device()
        assert _wait(lambda: rig.device_resets == 1)
        assert rig.wait_reapplied(5.0)
        assert rig.reapply_errors == []
        assert not any(s.startswith("set out.cal_") for s in sent), sent
        assert _cal_on_device(rig) == CAL
        assert rig.get("mode") == "sine"
        assert rig.get("sine.amplitude_v") == 1.5


def test_a_400_command_flood_on_the_bench_drops_no_byte(bench: VirtualBench) -> None:
    fd = os.open(bench.port, os.O_RDWR | os.O_NOCTTY)
    try:
        flood = b"".join(f"@{i} ping\n".encode() for i in range(400))
        view = memoryview(flood)
        while view:
            n = os.write(fd, view)
            view = view[n:]
        got = b""
        deadline = time.monotonic() + 10.0
        while got.count(b" ok ping ") < 400 and time.monotonic() < deadline:
            ready, _, _ = select.select([fd], [], [], 0.2)
            if ready:
                got += os.read(fd, 65536)
    finally:
        os.close(fd)
    assert got.count(b" ok ping ") == 400
    assert bench.state().rx_drops == 0


def test_native_state_carries_the_amplifier_enable_line() -> None:
    fw = NativeFirmware(5)
    try:
        fw.step(50)
        assert fw.get_state().amp_enabled == 0
        assert fw.request("dc 1").command == "dc"
        fw.step(3)
        assert fw.get_state().amp_enabled == 1
        fw.inject_fault("unplug", True)
        fw.step(2)
        assert fw.get_state().amp_enabled == 0
    finally:
        fw.destroy()


def test_a_library_of_another_abi_version_is_a_clear_error() -> None:
    def old_version() -> int:
        return ABI_VERSION - 1

    lib = cast(Any, SimpleNamespace(meeso_native_abi_version=old_version))
    with pytest.raises(NativeLibraryError) as exc:
        check_abi_version(lib, Path("/opt/old/libmeeso_native.so"))
    text = str(exc.value)
    assert f"version {ABI_VERSION - 1}, this host needs {ABI_VERSION}" in text
    assert "/opt/old/libmeeso_native.so" in text and "make native" in text
