"""Fixtures: the native firmware library, a real-time virtual bench on a pty,
and an in-process runner of the `meeso` CLI.

The native library is required (no skipping): `make native` builds it, or set
MEESO_NATIVE_LIB to another build's libmeeso_native.so.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import pytest
from meeso.cli.main import main
from meeso.native import library_path
from meeso.vbench import VirtualBench


@pytest.fixture(autouse=True)
def _no_published_bench(
    monkeypatch: pytest.MonkeyPatch, tmp_path_factory: pytest.TempPathFactory
) -> None:
    """A developer's running `meeso bench` must not answer `--port auto` in tests."""
    from meeso.device import ports

    link = tmp_path_factory.mktemp("bench-link") / "meeso-bench"
    monkeypatch.setattr(ports, "bench_link_path", lambda: link)


@pytest.fixture(scope="session")
def native_lib() -> str:
    return str(library_path())  # raises with "build it with `make native`" if absent


@pytest.fixture
def bench(native_lib: str) -> Iterator[VirtualBench]:
    b = VirtualBench(seed=7).start()
    try:
        yield b
    finally:
        b.stop()
        assert b.error is None, f"the bench thread died: {b.error!r}"


@dataclass
class CliResult:
    code: int
    out: str
    err: str

    def json(self) -> Any:
        return json.loads(self.out)


class Cli:
    def __init__(self, capsys: pytest.CaptureFixture[str], port: str | None) -> None:
        self._capsys = capsys
        self.port = port

    def __call__(self, *argv: str, port: bool = True) -> CliResult:
        args = list(argv)
        if port and self.port is not None:
            args += ["--port", self.port]
        self._capsys.readouterr()
        try:
            code = main(args)
        except SystemExit as exc:  # argparse usage errors
            code = int(exc.code) if isinstance(exc.code, int) else 2
        captured = self._capsys.readouterr()
        return CliResult(code, captured.out, captured.err)


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str], bench: VirtualBench) -> Cli:
    return Cli(capsys, bench.port)


@pytest.fixture
def cli_nobench(capsys: pytest.CaptureFixture[str]) -> Cli:
    return Cli(capsys, None)


@pytest.fixture
def python() -> str:
    return sys.executable
