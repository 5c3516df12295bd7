"""`--port auto` falls back to a running virtual bench, and only to a live one."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from meeso.device import ports as ports_mod
from meeso.vbench import VirtualBench

if TYPE_CHECKING:
    from conftest import Cli


@pytest.fixture
def no_boards(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Path:
    monkeypatch.setattr(ports_mod._serial_ports, "comports", lambda: [])
    link = tmp_path / "meeso-bench"
    monkeypatch.setattr(ports_mod, "bench_link_path", lambda: link)
    return link


def test_auto_finds_the_running_bench(no_boards: Path, cli_nobench: Cli, native_lib: str) -> None:
    bench = VirtualBench(seed=5, link_path=no_boards).start()
    no_boards.with_suffix(".pid").write_text(f"{os.getpid()}\n")
    try:
        r = cli_nobench("info", "--json", port=False)
    finally:
        bench.stop()
    assert r.code == 0, r.err
    assert r.json()["board"] == "native"
    assert "virtual bench" in r.err


def test_auto_ignores_a_dead_bench(no_boards: Path, cli_nobench: Cli, tmp_path: Path) -> None:
    target = tmp_path / "pty-stand-in"
    target.write_text("")
    no_boards.symlink_to(target)
    # a pid that exited: the link may now point at someone else's terminal
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    no_boards.with_suffix(".pid").write_text(f"{dead.pid}\n")
    r = cli_nobench("info", port=False)
    assert r.code == 3
    assert "no Arduino Due found" in r.err and "meeso bench" in r.err


def test_flash_never_targets_the_bench(no_boards: Path, native_lib: str) -> None:
    bench = VirtualBench(seed=5, link_path=no_boards).start()
    no_boards.with_suffix(".pid").write_text(f"{os.getpid()}\n")
    try:
        assert ports_mod.resolve_port("auto") == str(no_boards)
        with pytest.raises(ports_mod.NoBoardError):
            ports_mod.resolve_port("auto", allow_bench=False)
    finally:
        bench.stop()
