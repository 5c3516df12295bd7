"""meeso.tools.selftest and `meeso selftest`: the levels, the fit, the limits, the
refusal without --dummy-load, the exit codes and the output left OFF (on the bench,
whose native board models the read-back and its faults)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest
from meeso import contract
from meeso.tools.selftest import (
    SelftestLimits,
    SelftestPoint,
    SelftestResult,
    fit_line,
    levels_v,
)
from meeso.vbench import VirtualBench

if TYPE_CHECKING:
    from conftest import Cli


def test_levels_span_plus_minus_three_volts_and_never_more() -> None:
    lv = levels_v(13, 3.0)
    assert len(lv) == 13
    assert lv[0] == -3.0 and lv[-1] == 3.0 and lv[6] == 0.0
    assert lv[1] == pytest.approx(-2.5)
    with pytest.raises(ValueError, match="span"):
        levels_v(13, 3.01)
    with pytest.raises(ValueError, match="span"):
        levels_v(13, 0.0)
    with pytest.raises(ValueError, match="3 levels"):
        levels_v(2, 3.0)


def test_fit_line_recovers_a_known_line() -> None:
    x = [-3.0, -1.0, 0.0, 2.0, 3.0]
    y = [1.1 * v - 0.02 for v in x]
    gain, offset = fit_line(x, y)
    assert gain == pytest.approx(1.1, abs=1e-12)
    assert offset == pytest.approx(-0.02, abs=1e-12)


def _result(gain: float, offset: float, linearity: float) -> SelftestResult:
    p = SelftestPoint(1.0, 2730, 1.0, gain + offset, 0.0)
    return SelftestResult((p,), gain, offset, linearity, SelftestLimits())


def test_limits_decide_pass_and_name_what_failed() -> None:
    assert _result(1.0, 0.0, 0.001).passed
    assert _result(1.029, 0.049, 0.029).passed
    bad_gain = _result(1.10, 0.0, 0.001)
    assert not bad_gain.passed and bad_gain.failures[0].startswith("gain 1.1000")
    assert _result(0.0, 0.0, 0.0).failures[0].startswith("gain")
    assert _result(1.0, -0.06, 0.0).failures == ["offset -0.0600 V is outside +-0.05 V"]
    assert _result(1.0, 0.0, 0.031).failures[0].startswith("linearity 0.0310 V")
    nan = _result(float("nan"), 0.0, 0.0)
    assert not nan.passed


def test_cli_refuses_without_the_dummy_load_confirmation(cli: Cli, bench: VirtualBench) -> None:
    before = bench.state()
    r = cli("selftest")
    assert r.code == 2
    assert "--dummy-load" in r.err and "IPMC" in r.err
    after = bench.state()
    assert after.mode == contract.MODES.index("off") and after.dac_code == before.dac_code


def test_cli_passes_on_the_bench_and_leaves_the_output_off(cli: Cli, bench: VirtualBench) -> None:
    r = cli("selftest", "--dummy-load", "--steps", "5", "-q")
    assert r.code == 0, r.out + r.err
    assert "\nPASS\n" in r.out and "output left OFF" in r.out
    assert len([ln for ln in r.out.splitlines() if ln.strip().startswith(("+", "-"))]) == 5
    st = bench.state()
    assert st.mode == contract.MODES.index("off") and st.amp_enabled == 0


def test_cli_fails_with_exit_1_on_a_gain_fault(cli: Cli, bench: VirtualBench) -> None:
    bench.inject_fault("amp_gain", True)
    r = cli("selftest", "--dummy-load", "--steps", "5", "--json")
    assert r.code == 1
    data = r.json()
    assert data["passed"] is False
    assert data["gain"] == pytest.approx(1.10, abs=0.01)
    assert data["failures"][0].startswith("gain")
    assert bench.state().mode == contract.MODES.index("off")


def test_cli_rejects_a_span_above_three_volts(cli: Cli) -> None:
    r = cli("selftest", "--dummy-load", "--span", "3.5")
    assert r.code == 2 and "span" in r.err
