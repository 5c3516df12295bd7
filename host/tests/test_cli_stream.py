"""`stream`, `plot` and Ctrl-C against the real-time virtual bench."""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING

import meeso
from meeso.tools.csvlog import COLUMNS, read_log
from meeso.vbench import VirtualBench, spawn_bench_process

if TYPE_CHECKING:
    from conftest import Cli


def _rows(path: Path) -> tuple[list[str], list[list[str]], list[str]]:
    header, rows, trailer = [], [], []
    seen_columns = False
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            (trailer if seen_columns else header).append(line)
        elif not seen_columns:
            assert line == ",".join(COLUMNS)
            seen_columns = True
        else:
            assert not trailer, "a row after the summary"
            rows.append(line.split(","))
    return header, rows, trailer


def test_stream_5s_at_1khz_has_no_gaps(cli: Cli, tmp_path: Path) -> None:
    out = tmp_path / "run.csv"
    r = cli("stream", "--duration", "5", "--rate", "1000", "--out", str(out), "--json", "-q")
    assert r.code == 0, r.err
    d = r.json()
    header, rows, trailer = _rows(out)
    assert 4800 <= len(rows) <= 5100
    assert d["frames"] == len(rows)
    assert d["gaps"] == 0 and d["dropped"] == 0
    seqs = [int(row[1]) for row in rows]
    assert all(b == a + 1 for a, b in itertools.pairwise(seqs))
    ticks = [int(row[2]) for row in rows]
    assert all(b == a + 1 for a, b in itertools.pairwise(ticks))  # 1 kHz = every tick
    assert trailer == [f"# summary frames={len(rows)} gaps=0 dropped=0 ended=duration"]
    text = "\n".join(header)
    for key in (
        "# fw=0.1.0",
        "# proto=1",
        "# boot=",
        "# host_start=",
        "# rate_hz=1000",
        "# requested_rate_hz=1000",
    ):
        assert key in text
    assert "# param square.phase_deg=270" in text
    assert sum(1 for h in header if h.startswith("# param ")) == 34
    assert all(len(row) == len(COLUMNS) for row in rows)


def test_stream_v_out_uses_the_device_calibration(
    cli: Cli, bench: VirtualBench, tmp_path: Path
) -> None:
    with meeso.connect(bench.port) as rig:
        rig.output_calibration(0, -2.0, 4095, 3.0)  # code 0 -> -2 V, 4095 -> 3 V
    assert cli("dc", "1").code == 0
    out = tmp_path / "cal.csv"
    r = cli("stream", "--duration", "0.5", "--rate", "100", "--out", str(out), "-q")
    assert r.code == 0, r.err
    _, cols = read_log(out)
    code = cols["dac_code"][-1]
    assert abs(cols["v_out_v"][-1] - (-2 + code * 5 / 4095)) < 1e-4
    assert abs(cols["v_out_v"][-1] - 1.0) < 0.01  # the firmware aimed code at 1 V


def test_stream_plot(cli: Cli, tmp_path: Path) -> None:
    out = tmp_path / "p.csv"
    r = cli("stream", "--duration", "1", "--rate", "200", "--out", str(out), "--plot", "--json")
    assert r.code == 0, r.err
    png = Path(r.json()["png"])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = cli("plot", str(out), "--out", str(tmp_path / "again.png"))
    assert r.code == 0 and (tmp_path / "again.png").stat().st_size > 1000


def test_plot_missing_file_is_a_usage_error(cli_nobench: Cli, tmp_path: Path) -> None:
    assert cli_nobench("plot", str(tmp_path / "nope.csv"), port=False).code == 2


def test_ctrl_c_during_stream_leaves_a_complete_file(tmp_path: Path) -> None:
    bench, port = spawn_bench_process(seed=5)
    out = tmp_path / "cut.csv"
    try:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "meeso.cli.main",
                "stream",
                "--rate",
                "1000",
                "--out",
                str(out),
                "--port",
                port,
                "-q",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:  # wait until rows are flowing
            if out.exists() and out.stat().st_size > 20_000:
                break
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=20)
    finally:
        bench.send_signal(signal.SIGTERM)
        bench.wait(timeout=10)
    assert proc.returncode == 0, stderr
    assert "wrote" in stdout
    header, rows, trailer = _rows(out)
    assert header[0] == "# meeso telemetry log"
    assert len(rows) > 100
    assert all(len(row) == len(COLUMNS) for row in rows)
    assert len(trailer) == 1 and trailer[0].startswith(f"# summary frames={len(rows)} ")
    assert trailer[0].endswith(" ended=interrupted")  # the file says why it ended
    assert "left running:" in stdout and "telemetry off" in stdout
    assert not os.path.exists(str(out) + ".tmp")


def test_stream_survives_a_device_reset(cli: Cli, bench: VirtualBench, tmp_path: Path) -> None:
    out = tmp_path / "reset.csv"
    assert cli("square", "--amplitude", "2", "--phase", "90").code == 0
    timer = threading.Timer(0.8, bench.reset_device)
    timer.start()
    try:
        r = cli("stream", "--duration", "2", "--rate", "500", "--out", str(out), "--json", "-q")
    finally:
        timer.cancel()
    assert r.code == 0, r.err
    lines = out.read_text().splitlines()
    notes = [i for i, line in enumerate(lines) if line.startswith("# device reset: boot ")]
    assert len(notes) == 1
    after = [line for line in lines[notes[0] + 1 :] if not line.startswith("#")]
    assert len(after) > 200  # the stream came back after the reset (re-applied)
    seqs_after = [int(line.split(",")[1]) for line in after]
    assert seqs_after[0] < 100  # a fresh boot's seq numbers
    # and so did the mode
    assert cli("get", "mode", "--json").json()["value"] == "square"
    assert cli("get", "square.amplitude_v", "--json").json()["value"] == 2


def test_stream_keeps_a_host_timeout_fed(cli: Cli, tmp_path: Path) -> None:
    assert cli("set", "sup.host_timeout_ms", "400").code == 0
    assert cli("dc", "1").code == 0
    out = tmp_path / "fed.csv"
    r = cli("stream", "--duration", "2", "--rate", "100", "--out", str(out), "-q")
    assert r.code == 0, r.err
    _, cols = read_log(out)
    assert len(cols["faults"]) > 100
    assert not any(int(f) & 0x20 for f in cols["faults"])  # never a host_timeout
    assert abs(cols["v_cmd_v"][-1] - 1.0) < 0.01
