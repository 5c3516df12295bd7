"""`meeso bench` as a process (pty + control socket), and the thin `bench run` /
`sim` front-ends (checked against a stand-in meeso_sim so the plumbing is
tested whatever state the simulator is in)."""

from __future__ import annotations

import contextlib
import json
import math
import signal
import subprocess
import sys
import time
import types
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meeso
import pytest
from meeso.vbench import BenchClient

if TYPE_CHECKING:
    from conftest import Cli


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a shell starts `meeso bench &`


def test_bench_started_as_a_background_job_still_stops_on_sigint(
    tmp_path: Path, native_lib: str
) -> None:
    link = tmp_path / "ttyMEESO"
    proc = subprocess.Popen(
        [sys.executable, "-m", "meeso.cli.main", "bench", "--link", str(link), "--seed", "5"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_ignore_sigint,
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == f"port={link}"
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=10)
        assert proc.returncode == 0
        assert not link.exists(), "the bench left its link behind"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_bench_process_with_control_socket(tmp_path: Path, native_lib: str) -> None:
    control = tmp_path / "ctl.sock"
    link = tmp_path / "ttyMEESO"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "meeso.cli.main",
            "bench",
            "--link",
            str(link),
            "--control",
            str(control),
            "--seed",
            "4",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.strip() == f"port={link}"
        deadline = time.monotonic() + 10
        while not control.exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        ctl = BenchClient(control)
        with meeso.connect(str(link)) as rig:
            assert rig.identify().board == "native"
            first = ctl.call("angle")
            time.sleep(0.25)
            later = ctl.call("angle")
            assert later["t_s"] > first["t_s"]  # simulated time runs
            for reply in (first, later):  # the default source turns at 1 Hz from angle 0
                assert reply["magnet_angle_rad"] == pytest.approx(2 * math.pi * reply["t_s"])
            ctl.inject_fault("unplug", True)
            deadline = time.monotonic() + 5
            while not rig.status().faults & 0x01 and time.monotonic() < deadline:
                time.sleep(0.01)
            assert rig.status().faults & 0x01
            ctl.inject_fault("unplug", False)
            boot = rig.boot_id
            ctl.reset_device()
            deadline = time.monotonic() + 5
            while rig.device_resets == 0 and time.monotonic() < deadline:
                time.sleep(0.01)
            assert rig.device_resets == 1 and rig.boot_id != boot
        with pytest.raises(RuntimeError, match="unknown control command"):
            ctl.call("frobnicate")
        ctl.close()
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=10)
        finally:  # a bench that ignores SIGINT must not outlive the test
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0
    assert not link.exists()  # the stable symlink is removed on exit


@pytest.fixture
def fake_sim(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    calls: dict[str, Any] = {}

    def run_scenario(scenario: Any, out_dir: Path, progress: bool) -> Path:
        calls["run_scenario"] = (scenario, out_dir, progress)
        out_dir.mkdir(parents=True, exist_ok=True)
        header = "t_s,magnet_angle_rad,bx_ut,by_ut,bz_ut,v_cmd_v,v_act_v,robot_x_mm\n"
        rows = "".join(f"{i / 1000},{i / 100},1,2,3,0,0,{i / 10}\n" for i in range(10))
        (out_dir / "trace.csv").write_text(header + rows)
        return out_dir / "trace.csv"

    def sweep(**kw: Any) -> dict[str, Any]:
        calls["sweep"] = kw
        return {"scenarios": [{"scheme": kw["scheme"], "value_v": 3.0, "phase_deg": None,
                               "speed_x0_mm_s": {"mean": 1.25, "ci95": 0.1}}]}  # fmt: skip

    class Table1:
        def format(self) -> str:
            return "TABLE-1-TEXT"

    def table1(trials: int, out_dir: Path, progress: bool, executor: Any = None) -> Table1:
        calls["table1"] = (trials, out_dir, progress)
        calls["executor"] = executor
        return Table1()

    def make_executor(name: str, *, scheduler: str | None, workers: int | None) -> Any:
        calls["make_executor"] = (name, scheduler, workers)
        return contextlib.nullcontext("EXECUTOR")

    pkg = types.ModuleType("meeso_sim")
    scen = types.ModuleType("meeso_sim.scenario")
    scen.run_scenario = run_scenario  # type: ignore[attr-defined]
    exp = types.ModuleType("meeso_sim.experiments")
    exp.sweep = sweep  # type: ignore[attr-defined]
    exp.table1 = table1  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "meeso_sim", pkg)
    monkeypatch.setitem(sys.modules, "meeso_sim.scenario", scen)
    monkeypatch.setitem(sys.modules, "meeso_sim.experiments", exp)
    ex = types.ModuleType("meeso_sim.executor")
    ex.make_executor = make_executor  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "meeso_sim.executor", ex)
    return calls


def test_bench_run_front_end(fake_sim: dict[str, Any], cli_nobench: Cli, tmp_path: Path) -> None:
    scenario = tmp_path / "s.json"
    scenario.write_text(json.dumps({"duration_s": 1}))
    r = cli_nobench("bench", "run", str(scenario), "--out", str(tmp_path / "o"), "--json", "-q",
                    port=False)  # fmt: skip
    assert r.code == 0, r.err
    assert r.json()["trace"].endswith("trace.csv")
    assert (tmp_path / "o" / "trace.png").stat().st_size > 0  # the plot beside the trace
    assert fake_sim["run_scenario"] == (scenario, tmp_path / "o", False)
    r = cli_nobench("bench", "run", str(tmp_path / "missing.json"), "--out", "x", port=False)
    assert r.code == 2 and "does not exist" in r.err


def test_sim_sweep_front_end(fake_sim: dict[str, Any], cli_nobench: Cli, tmp_path: Path) -> None:
    r = cli_nobench("sim", "sweep", "--scheme", "square", "--values", "3", "--phases",
                    "0,90,180,270", "--trials", "4", "--controller", "firmware", "--out",
                    str(tmp_path), port=False)  # fmt: skip
    assert r.code == 0, r.err
    kw = fake_sim["sweep"]
    assert kw["scheme"] == "square" and kw["values_v"] == [3.0]
    assert kw["phases_deg"] == [0.0, 90.0, 180.0, 270.0]
    assert kw["trials"] == 4 and kw["controller"] == "firmware" and kw["out_dir"] == tmp_path
    assert "1.250" in r.out


def test_sim_table1_front_end(fake_sim: dict[str, Any], cli_nobench: Cli, tmp_path: Path) -> None:
    r = cli_nobench("sim", "table1", "--trials", "5", "--out", str(tmp_path), port=False)
    assert r.code == 0, r.err
    assert r.out.strip() == "TABLE-1-TEXT"
    assert fake_sim["table1"] == (5, tmp_path, True)
    assert fake_sim["make_executor"] == ("local", None, None)  # the default executor
    assert fake_sim["executor"] == "EXECUTOR"


def test_sim_missing_is_a_clear_usage_error(
    monkeypatch: pytest.MonkeyPatch, cli_nobench: Cli, tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "meeso_sim.experiments", None)
    r = cli_nobench("sim", "table1", "--out", str(tmp_path), port=False)
    assert r.code == 2 and "meeso_sim.experiments is not available" in r.err
