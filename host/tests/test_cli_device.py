"""The CLI end to end against the native firmware on the virtual bench (a pty)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from meeso.vbench import VirtualBench

if TYPE_CHECKING:
    from conftest import Cli


def test_help_is_useful(cli_nobench: Cli) -> None:
    r = cli_nobench("--help", port=False)
    assert r.code == 0
    for word in ("ports", "stream", "calibrate", "bench", "exit codes"):
        assert word in r.out
    r = cli_nobench("square", "--help", port=False)
    assert r.code == 0 and "--phase" in r.out and "--port" in r.out and "--json" in r.out


def test_usage_error_exit_code(cli_nobench: Cli) -> None:
    assert cli_nobench("dc", port=False).code == 2  # missing V
    assert cli_nobench("frobnicate", port=False).code == 2


def test_info_json(cli: Cli) -> None:
    r = cli("info", "--json")
    assert r.code == 0, r.err
    d = r.json()
    assert d["proto"] == 1
    assert d["board"] == "native"
    assert len(d["boot"]) == 8
    assert d["status"]["mode"] == "off"
    human = cli("info")
    assert "protocol 1" in human.out and d["boot"] in human.out


def test_status_json(cli: Cli) -> None:
    d = cli("status", "--json").json()
    assert d["mode"] == "off"
    assert d["v_cmd_v"] == pytest.approx(0.0, abs=0.01)
    assert d["faults_names"] == []


def _get(cli: Cli, name: str) -> object:
    r = cli("get", name, "--json")
    assert r.code == 0, r.err
    return r.json()["value"]


def test_each_mode_set_and_read_back(cli: Cli) -> None:
    r = cli("dc", "1.5", "--json")
    assert r.code == 0, r.err
    assert float(r.json()["voltage_v"]) == 1.5
    assert _get(cli, "mode") == "dc"
    assert _get(cli, "dc.voltage_v") == 1.5

    r = cli("sine", "--amplitude", "2", "--phase", "90", "--offset", "0.5", "--json")
    assert r.code == 0, r.err
    assert _get(cli, "mode") == "sine"
    assert _get(cli, "sine.amplitude_v") == 2
    assert _get(cli, "sine.phase_deg") == 90
    assert _get(cli, "sine.offset_v") == 0.5

    r = cli("square", "--amplitude", "3", "--phase", "270", "--duty", "0.25", "--json")
    assert r.code == 0, r.err
    assert _get(cli, "mode") == "square"
    assert _get(cli, "square.phase_deg") == 270
    assert _get(cli, "square.duty") == 0.25

    r = cli("delay", "--samples", "300", "--amplitude", "2.5", "--json")
    assert r.code == 0, r.err
    assert _get(cli, "mode") == "delay"
    assert _get(cli, "delay.samples") == 300
    assert _get(cli, "delay.amplitude_v") == 2.5

    # a mode command keeps the keys left out
    assert cli("sine", "--phase", "45").code == 0
    assert _get(cli, "sine.amplitude_v") == 2 and _get(cli, "sine.phase_deg") == 45

    r = cli("off", "--json")
    assert r.code == 0 and r.json()["command"] == "off"
    assert _get(cli, "mode") == "off"


def test_device_errors_exit_1_with_the_code(cli: Cli) -> None:
    r = cli("dc", "5")
    assert r.code == 1
    assert "E_RANGE" in r.err and "[-3,3]" in r.err.replace(" ", "")
    r = cli("get", "no.such")
    assert r.code == 1 and "E_UNKNOWN" in r.err
    r = cli("set", "sine.amplitude_v", "abc")
    assert r.code == 1 and "E_ARG" in r.err
    # nothing changed
    assert _get(cli, "mode") == "off"
    assert _get(cli, "sine.amplitude_v") == 3


def test_params_table(cli: Cli) -> None:
    d = cli("params", "--json").json()["params"]
    names = [p["name"] for p in d]
    # the order of docs/protocol.md
    assert names[:5] == [
        "mode",
        "dc.voltage_v",
        "sine.amplitude_v",
        "sine.phase_deg",
        "sine.offset_v",
    ]
    assert names[-3:] == ["tele.rate_hz", "table.phase_deg", "term.echo"]
    assert len(names) == 34
    by = {p["name"]: p for p in d}
    # numbers are JSON numbers (an enum's value stays its name)
    assert by["square.phase_deg"]["value"] == 270
    assert by["delay.samples"]["min"] == 1 and by["delay.samples"]["max"] == 2000
    assert by["mode"]["value"] == "off" and by["cal.w_xx"]["value"] == 0.001
    human = cli("params")
    assert "cal.w_xx" in human.out


def test_set_returns_applied_value(cli: Cli) -> None:
    r = cli("set", "delay.axis", "x", "--json")
    assert r.code == 0 and r.json()["value"] == "x"
    r = cli("set", "phase.latency_ms", "2.5", "--json")
    assert r.json()["value"] == 2.5
    assert _get(cli, "phase.latency_ms") == 2.5


def test_clear_ping(cli: Cli, bench: VirtualBench) -> None:
    bench.inject_fault("unplug", True)
    for _ in range(100):
        if "sensor_nak" in cli("status", "--json").json()["faults_names"]:
            break
    bench.inject_fault("unplug", False)
    r = cli("clear", "--json")
    assert r.code == 0
    assert "sensor_nak" in r.json()["latched_before_names"]
    r = cli("ping", "--json")
    assert r.code == 0 and r.json()["tick"] > 0 and r.json()["rtt_ms"] > 0


def test_reset_gives_new_boot_id(cli: Cli) -> None:
    cli("dc", "1")
    r = cli("reset", "--json")
    assert r.code == 0, r.err
    d = r.json()
    assert d["boot"] != d["old_boot"]
    assert _get(cli, "mode") == "off"  # back to boot defaults


def test_ports_lists_nothing_here(cli_nobench: Cli) -> None:
    r = cli_nobench("ports", "--json", port=False)
    assert r.code == 0 and r.json() == {"ports": [], "benches": []}


def test_calibrate_sensor_recovers_the_bench_geometry(cli: Cli, bench: VirtualBench) -> None:
    src = bench.source
    r = cli("calibrate", "sensor", "--revolutions", "2", "--json", "-q")
    assert r.code == 0, r.err
    d = r.json()
    # RotatingDipole: bx = 2k cos + ox, by = k sin + oy
    k = src.k_ut  # type: ignore[attr-defined]
    ox, oy, _ = src.offset_ut  # type: ignore[attr-defined]
    assert d["offset_x_ut"] == pytest.approx(ox, abs=5.0)
    assert d["offset_y_ut"] == pytest.approx(oy, abs=5.0)
    assert d["w_xx"] == pytest.approx(1 / (2 * k), rel=0.02)
    assert d["w_yy"] == pytest.approx(1 / k, rel=0.02)
    assert abs(d["w_xy"]) < 2e-5 and abs(d["w_yx"]) < 2e-5
    assert d["revolutions"] >= 1.9
    assert _get(cli, "cal.w_yy") == pytest.approx(1 / k, rel=0.02)
    # with the whitening on, the device's angle follows the true magnet angle
    # (theta_rad is the estimate for the next DAC edge, one tick after `tick`)
    errs = []
    for _ in range(40):
        st = cli("status", "--json").json()
        if st["lock"] != "locked":
            continue
        truth = bench.magnet_angle_at_tick(st["tick"] + 1)
        errs.append(abs(math.remainder(st["theta_rad"] - truth, 2 * math.pi)))
        if len(errs) == 5:
            break
    assert len(errs) == 5, "the tracker did not lock after the calibration"
    assert max(errs) < 0.05


def test_calibrate_sensor_zero_now(cli: Cli, bench: VirtualBench) -> None:
    r = cli("calibrate", "sensor", "--duration", "1.5", "--zero-now", "--json", "-q")
    assert r.code == 0, r.err
    zero = r.json()["zero_rad"]
    assert zero is not None and -math.pi <= zero <= math.pi
    assert _get(cli, "cal.zero_rad") == pytest.approx(zero, abs=1e-3)


def test_calibrate_sensor_rejects_a_still_magnet(
    cli: Cli, capsys: pytest.CaptureFixture[str]
) -> None:
    still = VirtualBench(lambda t: (500.0, 200.0, 0.0), seed=3, noise_ut=3.0).start()
    try:
        r = cli("calibrate", "sensor", "--duration", "1", "--port", still.port, "-q", port=False)
    finally:
        still.stop()
    assert r.code == 1
    assert any(w in r.err for w in ("revolution", "ellipse", "magnet")), r.err


def test_calibrate_output_non_interactive(cli: Cli) -> None:
    r = cli("calibrate", "output", "--measured=-1.9,2.1", "--json")
    assert r.code == 0, r.err
    d = r.json()
    assert d["volts_a"] == -1.9 and d["volts_b"] == 2.1
    assert d["code_a"] < 2048 < d["code_b"]
    assert _get(cli, "out.cal_volts_a") == -1.9
    assert _get(cli, "out.cal_code_b") == d["code_b"]
    assert _get(cli, "mode") == "off"
    # the new map: code_a..code_b spans -1.9..2.1 V, so dc 2.1 lands on code_b
    r = cli("dc", "2.1", "--json")
    assert r.code == 0
    st = cli("status", "--json").json()
    assert abs(st["dac_code"] - d["code_b"]) <= 1


def test_trace_records_the_wire(cli: Cli, tmp_path: Path) -> None:
    trace = tmp_path / "wire.log"
    assert cli("ping", "--trace", str(trace)).code == 0
    lines = trace.read_text().splitlines()
    sent = [line for line in lines if " > " in line]
    got = [line for line in lines if " < " in line]
    assert any(" > @" in s and " id*" in s for s in sent)
    assert any(" ping*" in s for s in sent)
    assert any(" ok ping tick=" in g for g in got)


def test_calibrate_zero_reads_the_held_magnet_as_its_mark(cli: Cli) -> None:
    """A still field at angle atan2(200, 500) under a unit-radius calibration: the
    zero that makes it read 0 deg (or 90 deg) follows from geometry alone."""
    still = VirtualBench(lambda t: (500.0, 200.0, 0.0), seed=3, noise_ut=0.5).start()
    try:
        inv_r = 1.0 / math.hypot(500.0, 200.0)
        for name, value in (("cal.w_xx", inv_r), ("cal.w_yy", inv_r)):
            assert cli("set", name, str(value), "--port", still.port, port=False).code == 0
        r = cli("calibrate", "zero", "--json", "--port", still.port, port=False)
        assert r.code == 0, r.err
        assert r.json()["zero_rad"] == pytest.approx(-math.atan2(200.0, 500.0), abs=2e-3)
        got = cli("get", "cal.zero_rad", "--json", "--port", still.port, port=False).json()
        assert got["value"] == pytest.approx(-math.atan2(200.0, 500.0), abs=2e-3)
        r = cli("calibrate", "zero", "--angle", "90", "--json", "--port", still.port, port=False)
        assert r.json()["zero_rad"] == pytest.approx(math.pi / 2 - math.atan2(200, 500), abs=2e-3)
    finally:
        still.stop()


def test_calibrate_zero_refuses_an_uncalibrated_sensor(cli: Cli) -> None:
    still = VirtualBench(lambda t: (100.0, 50.0, 0.0), seed=3, noise_ut=0.5).start()
    try:
        r = cli("calibrate", "zero", "--port", still.port, "-q", port=False)
    finally:
        still.stop()
    assert r.code == 1
    assert "calibrate sensor" in r.err


def test_params_save_and_restore_round_trip(cli: Cli, tmp_path: Path) -> None:
    """A saved configuration comes back on a freshly booted board, calibration
    included, but restoring never switches the law on."""
    for argv in (
        ("set", "cal.zero_rad", "0.5"),
        ("set", "phase.latency_ms", "2.5"),
        ("square", "--amplitude", "2", "--phase", "90"),
    ):
        assert cli(*argv).code == 0
    assert cli("calibrate", "output", "--measured=-2.1,1.9", "-q").code == 0
    saved = cli("params", "--json")
    assert saved.code == 0
    path = tmp_path / "rig.json"
    path.write_text(saved.out)
    want = {p["name"]: p["value"] for p in saved.json()["params"]}
    assert want["mode"] == "off"  # calibrate output leaves the output OFF
    assert cli("square", "--amplitude", "2").code == 0
    assert cli("reset").code == 0  # back to firmware defaults, a new boot
    assert _get(cli, "cal.zero_rad") == 0
    r = cli("params", "--restore", str(path), "--json")
    assert r.code == 0, r.err
    got = {p["name"]: p["value"] for p in cli("params", "--json").json()["params"]}
    assert got == want
    assert _get(cli, "out.cal_volts_a") == -2.1 and _get(cli, "square.amplitude_v") == 2


def test_params_restore_refuses_a_foreign_file(cli: Cli, tmp_path: Path) -> None:
    bad = tmp_path / "x.json"
    bad.write_text('{"params": [{"name": "warp.drive", "value": 9}]}')
    r = cli("params", "--restore", str(bad))
    assert r.code == 2 and "warp.drive" in r.err
