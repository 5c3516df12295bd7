"""Unit tests without a device: ellipse fit, CSV log, flash commands, value formatting."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from meeso.device.protocol import TelemetryFrame
from meeso.device.rig import Identity, ParamInfo, format_value, parse_value
from meeso.tools.csvlog import CsvLog, OutputCalibration, read_log
from meeso.tools.ellipse import CalibrationError, check_fit, fit_ellipse, oriented, zero_for
from meeso.tools.flash import FlashError, bossac_command, flash

Arr = np.ndarray


def _ellipse(n: int, turns: float, a: float, b: float, tilt: float, cx: float, cy: float,
             sense: int = 1, noise: float = 0.0, seed: int = 0) -> tuple[Arr, Arr]:  # fmt: skip
    t = sense * np.linspace(0, 2 * np.pi * turns, n)
    u, v = a * np.cos(t), b * np.sin(t)
    x = cx + u * math.cos(tilt) - v * math.sin(tilt)
    y = cy + u * math.sin(tilt) + v * math.cos(tilt)
    rng = np.random.default_rng(seed)
    return x + rng.normal(0, noise, n), y + rng.normal(0, noise, n)


def test_fit_recovers_a_tilted_ellipse() -> None:
    a, b, tilt, cx, cy = 1800.0, 600.0, 0.4, 120.0, -340.0
    x, y = _ellipse(2000, 2.0, a, b, tilt, cx, cy, noise=2.0)
    fit = fit_ellipse(x, y)
    assert fit.offset_x_ut == pytest.approx(cx, abs=3)
    assert fit.offset_y_ut == pytest.approx(cy, abs=3)
    # W is the symmetric inverse square root of the ellipse's shape matrix R diag(a^2, b^2) R^T
    r = np.array([[math.cos(tilt), -math.sin(tilt)], [math.sin(tilt), math.cos(tilt)]])
    expected = r @ np.diag([1 / a, 1 / b]) @ r.T
    assert np.allclose(np.array(fit.w), expected, rtol=0.02, atol=2e-5)
    assert fit.residual_rms < 0.01
    assert fit.revolutions == pytest.approx(2.0, abs=0.01)
    assert fit.sense == 1
    check_fit(fit)


def test_orientation_flips_the_second_row() -> None:
    x, y = _ellipse(1000, 1.5, 1000, 700, 0.0, 0, 0, sense=-1)
    fit = fit_ellipse(x, y)
    assert fit.sense == -1
    pos = oriented(fit, +1)
    assert pos.w[1] == (-fit.w[1][0], -fit.w[1][1]) and pos.w[0] == fit.w[0]
    # the oriented map's angle now increases along the data
    ang = np.unwrap([pos.whitened_angle_rad(float(p), float(q)) for p, q in zip(x, y, strict=True)])
    assert ang[-1] - ang[0] > 2 * math.pi
    assert oriented(fit, -1) is fit


def test_zero_for_makes_a_point_read_zero() -> None:
    x, y = _ellipse(800, 1.2, 900, 900, 0.0, 10, 20)
    fit = fit_ellipse(x, y)
    z = zero_for(fit, 10.0, 20.0 + 900.0)  # the field at +90 degrees
    assert z == pytest.approx(-math.pi / 2, abs=0.01)


def test_bad_fits_are_rejected() -> None:
    rng = np.random.default_rng(1)
    with pytest.raises(CalibrationError):
        check_fit(fit_ellipse(rng.normal(0, 100, 500), rng.normal(0, 100, 500)))
    x, y = _ellipse(500, 0.5, 1000, 500, 0, 0, 0)
    with pytest.raises(CalibrationError, match="revolution"):
        check_fit(fit_ellipse(x, y))
    with pytest.raises(CalibrationError, match="did not change"):
        fit_ellipse(np.full(100, 5.0), np.full(100, 7.0))
    with pytest.raises(CalibrationError, match="at least"):
        fit_ellipse([1.0, 2.0], [3.0, 4.0])


def test_output_calibration_map() -> None:
    cal = OutputCalibration(100, -2.0, 4000, 2.0)
    assert cal.volts(100) == -2.0 and cal.volts(4000) == 2.0
    assert cal.volts(2050) == pytest.approx(0.0)
    assert math.isnan(OutputCalibration(5, 1.0, 5, 2.0).volts(5))


def _frame(seq: int, code: int = 2048) -> TelemetryFrame:
    return TelemetryFrame(seq, seq + 10, 1.5, -2.25, 3.1416, 1.0, 2, 0.5, code, 0x4, 40)


def test_csvlog_counts_gaps_and_writes_a_summary(tmp_path: Path) -> None:
    ident = Identity(1, "0.1.0", "abc", "0000BEEF", "native", "pipe")
    params = [
        ParamInfo(0, "mode", "e", "-", "0", "4", "sine"),
        ParamInfo(1, "out.cal_code_a", "i", "code", "0", "4095", "0"),
        ParamInfo(2, "out.cal_volts_a", "f", "V", "-20", "20", "-3"),
        ParamInfo(3, "out.cal_code_b", "i", "code", "0", "4095", "4095"),
        ParamInfo(4, "out.cal_volts_b", "f", "V", "-20", "20", "3"),
    ]
    path = tmp_path / "x.csv"
    log = CsvLog(path, identity=ident, params=params, rate_hz=500, port="/dev/pts/9")
    for i, seq in enumerate([5, 6, 9, 10, 14]):
        log.write(_frame(seq, code=4095 if seq == 14 else 2048), host_t_s=i * 0.002)
    log.close(dropped=2)
    assert log.gaps == 2 + 3
    meta, cols = read_log(path)
    assert meta["boot"] == "0000BEEF" and meta["param mode"] == "sine" and meta["rate_hz"] == "500"
    assert meta["summary frames"] == "5 gaps=5 dropped=2"
    assert cols["seq"] == [5, 6, 9, 10, 14]
    assert cols["v_out_v"][-1] == 3.0
    assert cols["faults"][0] == 4
    assert path.read_text().splitlines()[-1] == "# summary frames=5 gaps=5 dropped=2"


def test_value_formatting() -> None:
    assert format_value(2.5) == "2.5"
    assert format_value(1 / 1500) == "0.00066666667"
    assert format_value(-0.0) == "0"
    assert format_value(True) == "1"
    assert format_value("y") == "y"
    assert parse_value("3") == 3 and parse_value("0.25") == 0.25 and parse_value("sine") == "sine"


def test_bossac_command_follows_platform_txt() -> None:
    cmd = bossac_command("/dev/ttyACM0", Path("fw.bin"), native_usb=True)
    assert cmd == ["bossac", "--port=ttyACM0", "-U", "true", "-e", "-w", "-v", "-b", "fw.bin", "-R"]


def test_flash_without_tools_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("shutil.which", lambda name: None)
    with pytest.raises(FlashError, match="neither arduino-cli nor bossac"):
        flash("/dev/ttyACM0", say=lambda m: None)


def test_flash_with_arduino_cli(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("shutil.which", lambda name: "/usr/bin/" + name)
    ran: list[list[str]] = []
    cmd = flash("/dev/ttyACM0", say=lambda m: None, run=lambda c: ran.append(c) or 0)
    assert ran == [cmd]
    assert cmd[:2] == ["arduino-cli", "upload"] and "--port" in cmd and "/dev/ttyACM0" in cmd
    with pytest.raises(FlashError, match="exit code 3"):
        flash("/dev/ttyACM0", say=lambda m: None, run=lambda c: 3)


def test_cli_flash_without_tools(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from meeso.cli.main import main

    monkeypatch.setattr("shutil.which", lambda name: None)
    assert main(["flash", "--port", "/dev/ttyACM9"]) == 1
    assert "neither arduino-cli nor bossac" in capsys.readouterr().err
    assert main(["flash", "--port", "/dev/ttyACM9", "--tool", "bossac"]) == 1
    assert "bossac is not installed" in capsys.readouterr().err
