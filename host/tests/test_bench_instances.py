"""Benches behave like boards: a second `meeso bench` never takes the first one's link,
each start has its own boot id, `--port auto` with two asks which, `meeso ports` lists
them, and the magnet can be held still (to practise `calibrate zero`)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from meeso.vbench.field_sources import RotatingDipole, SteeredMagnet

if TYPE_CHECKING:
    from conftest import Cli

MEESO = [sys.executable, "-m", "meeso.cli.main"]


@pytest.fixture
def two_benches(tmp_path: Path, native_lib: str) -> Iterator[tuple[dict[str, str], list[str]]]:
    run = tmp_path / "run"
    run.mkdir(mode=0o700)
    env = dict(os.environ, XDG_RUNTIME_DIR=str(run), MEESO_NATIVE_LIB=native_lib)
    procs: list[subprocess.Popen[str]] = []
    ports: list[str] = []
    try:
        for _ in range(2):
            p = subprocess.Popen(
                [*MEESO, "bench", "--source", "dipole"],
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
            procs.append(p)
            assert p.stdout is not None
            line = p.stdout.readline()
            assert line.startswith("port="), line
            ports.append(line.strip().split("=", 1)[1])
        yield env, ports
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.communicate(timeout=10)
        assert not list(run.glob("*.pid")), "a stopped bench left its pid file"


def _meeso(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*MEESO, *args], env=env, capture_output=True, text=True, timeout=60)


def test_a_second_bench_takes_the_next_link_with_its_own_boot_id(
    two_benches: tuple[dict[str, str], list[str]],
) -> None:
    env, ports = two_benches
    uid = os.getuid()
    assert [Path(p).name for p in ports] == [f"meeso-bench-{uid}", f"meeso-bench-{uid}-2"]
    boots = [json.loads(_meeso(env, "info", "--json", "--port", p).stdout)["boot"] for p in ports]
    assert boots[0] != boots[1], "each start has a fresh boot id"
    listed = json.loads(_meeso(env, "ports", "--json").stdout)["benches"]
    assert [b["link"] for b in listed] == ports
    r = _meeso(env, "info")  # --port auto with two benches: asks which
    assert r.returncode == 3
    assert "several virtual benches" in r.stderr and ports[1] in r.stderr
    assert "pass --port" in r.stderr


def test_global_options_before_the_command(cli: Cli) -> None:
    assert cli.port is not None
    r = cli("--port", cli.port, "--json", "--timeout", "2", "status", port=False)
    assert r.code == 0, r.err
    assert r.json()["mode"] == "off"
    r = cli("--json", "get", "mode")  # and --port after it
    assert r.code == 0 and r.json() == {"name": "mode", "value": "off"}


def test_a_held_magnet_stays_put_and_turns_again() -> None:
    src = SteeredMagnet(RotatingDipole(freq_hz=1.0))
    src.set(0.3, hz=0.0, angle_deg=90.0)
    held = [src.field_at(t) for t in (0.5, 1.0, 7.3)]
    assert held[0] == held[1] == held[2]
    assert math.degrees(src.magnet_angle_rad(2.0)) % 360 == pytest.approx(90.0)
    assert src.field_at(0.1) != held[0]  # before the change it turned
    src.set(5.0, hz=2.0)
    assert math.degrees(src.magnet_angle_rad(5.25) - src.magnet_angle_rad(5.0)) == pytest.approx(
        180.0
    )


def test_bench_magnet_command_and_calibrate_zero_on_a_held_magnet(
    two_benches: tuple[dict[str, str], list[str]],
) -> None:
    env, ports = two_benches
    r = _meeso(env, "bench", "magnet", "--hz", "0", "--angle-deg", "0", "--port", ports[0])
    assert r.returncode == 0 and "magnet stopped at 0 deg" in r.stdout, r.stderr
    r = _meeso(env, "calibrate", "zero", "--port", ports[0], "--json")
    assert r.returncode == 0, r.stderr
    r = _meeso(env, "status", "--json", "--port", ports[0])
    assert abs(json.loads(r.stdout)["freq_hz"]) < 0.2
