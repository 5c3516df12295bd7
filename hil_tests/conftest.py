"""pytest options, markers and the `dut` fixtures of the system suite.

    pytest hil_tests                                  # the virtual bench (default)
    pytest hil_tests --port /dev/ttyACM0 --rig-fixtures magnet,loopback,ipmc

Markers (registered in pyproject.toml): rig_magnet / rig_loopback / rig_ipmc
need that fixture on a rig (declared with --rig-fixtures; the bench has all);
bench_only("<manual step>") needs the bench's control API and on a rig skips
naming the manual step of docs/testing.md; slow marks long runs.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

import meeso
import pytest
from meeso.native import library_path
from meeso.vbench import VirtualBench
from meeso_sim.bench_model import BenchModel

from .support.dut import FIXTURES, Dut, RigSession
from .support.manual import DOC, manual_reason

DutFactory = Callable[..., Dut]


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("meeso", "meeso system tests (hil_tests)")
    group.addoption(
        "--port",
        default=None,
        help="serial port of a real meeso board (e.g. /dev/ttyACM0, or 'auto'); "
        "default: the virtual bench",
    )
    group.addoption(
        "--rig-fixtures",
        default="",
        help="what the rig has, comma separated: magnet,loopback,ipmc (see docs/testing.md)",
    )
    group.addoption(
        "--soak-duration",
        type=float,
        default=30.0,
        help="seconds of 1 kHz telemetry in test_soak.py (default 30; make soak sets it)",
    )
    group.addoption(
        "--bench-seed", type=int, default=7, help="seed of the virtual bench's firmware"
    )


def _declared_fixtures(config: pytest.Config) -> frozenset[str]:
    if config.getoption("--port") is None:
        return frozenset(FIXTURES)
    raw = str(config.getoption("--rig-fixtures") or "")
    names = frozenset(n.strip() for n in raw.split(",") if n.strip())
    unknown = names - set(FIXTURES)
    if unknown:
        raise pytest.UsageError(
            f"--rig-fixtures: unknown {', '.join(sorted(unknown))}; use {', '.join(FIXTURES)}"
        )
    return names


def pytest_configure(config: pytest.Config) -> None:
    config.stash[_FIXTURES_KEY] = _declared_fixtures(config)


_FIXTURES_KEY = pytest.StashKey[frozenset[str]]()


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    on_rig = config.getoption("--port") is not None
    have = config.stash[_FIXTURES_KEY]
    for item in items:
        if "hil_tests" not in item.nodeid:
            continue
        for name in FIXTURES:
            if item.get_closest_marker(f"rig_{name}") is not None and name not in have:
                item.add_marker(
                    pytest.mark.skip(
                        reason=f"needs the rig fixture '{name}' (see 'Markers' in {DOC}); "
                        f"declare it with --rig-fixtures {name} once it is wired"
                    )
                )
        bench_only = item.get_closest_marker("bench_only")
        if on_rig and bench_only is not None:
            step = str(bench_only.args[0]) if bench_only.args else "true-angle"
            item.add_marker(pytest.mark.skip(reason=manual_reason(step)))


# ---------------------------------------------------------------- rig ------
@pytest.fixture(scope="session")
def rig_session(request: pytest.FixtureRequest) -> Iterator[RigSession | None]:
    port = request.config.getoption("--port")
    if port is None:
        yield None
        return
    # keep_running: the suite manages the device itself (no safe-exit OFF, no armed timeout)
    rig = meeso.connect(port, timeout_s=1.0, keep_running=True)
    session = RigSession(rig=rig, found={p.name: p.value for p in rig.params()})
    try:
        yield session
    finally:
        with contextlib.suppress(Exception):
            session.rig.off()
        session.rig.close()


def _restore(session: RigSession) -> None:
    """Back to the state found at session start: output off first, then every
    parameter that differs (mode last)."""
    rig, found = session.rig, session.found
    if not rig.transport.alive:  # a test went away and did not come back
        rig = session.rig = meeso.connect(rig.transport.port, timeout_s=1.0, keep_running=True)
    with contextlib.suppress(Exception):
        rig.request("stream 0")
    rig.off()
    now = {p.name: p.value for p in rig.params()}
    for name, value in found.items():
        if name != "mode" and now.get(name) != value:
            rig.set(name, value)
    if now.get("mode") != found.get("mode", "off"):
        rig.set("mode", found.get("mode", "off"))
    rig.clear()


@pytest.fixture
def dut_factory(
    request: pytest.FixtureRequest, rig_session: RigSession | None
) -> Iterator[DutFactory]:
    """dut_factory(model=None, *, reapply=False, on_reset=None) -> Dut.

    On the bench: a fresh bench whose field source is `model` (a BenchModel,
    default: the simulator's geometry at 1 Hz). On a rig: the session's
    connection (`model` is ignored: the rig's magnet turns as it turns)."""
    made: list[tuple[Dut, VirtualBench | None]] = []
    seed = int(request.config.getoption("--bench-seed"))
    fixtures = request.config.stash[_FIXTURES_KEY]

    def make(
        model: BenchModel | None = None,
        *,
        reapply: bool = False,
        on_reset: meeso.ResetCallback | None = None,
    ) -> Dut:
        if rig_session is not None:
            rig = rig_session.rig
            rig.reapply = reapply
            rig.on_reset = on_reset
            d = Dut(rig=rig, bench=None, model=None, fixtures=fixtures, session=rig_session)
            made.append((d, None))
            return d
        library_path()  # a clear "build it with `make native`" if missing
        model = model or BenchModel(1.0)
        bench = VirtualBench(model, seed=seed).start()
        try:
            rig = meeso.connect(
                bench.port, timeout_s=1.0, reapply=reapply, on_reset=on_reset, keep_running=True
            )
        except BaseException:
            bench.stop()
            raise
        d = Dut(rig=rig, bench=bench, model=model, fixtures=fixtures)
        made.append((d, bench))
        return d

    yield make
    errors: list[str] = []
    for d, bench in made:
        if bench is None:
            assert rig_session is not None
            _restore(rig_session)
            continue
        with contextlib.suppress(Exception):
            d.rig.close()
        bench.stop()
        if bench.error is not None:
            errors.append(repr(bench.error))
    assert not errors, f"the virtual bench thread died: {errors}"


@pytest.fixture
def dut(dut_factory: DutFactory) -> Dut:
    """The device under test with the default field (bench: 1 Hz)."""
    return dut_factory()
