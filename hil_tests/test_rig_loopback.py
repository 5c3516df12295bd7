"""The output self-test over the read-back (`rig_loopback`; docs/firmware.md, "Output
self-test").

Time base: the bench's per-tick state and the device's own tick counter (the
`loopback` reply names the tick of its block's last reading; the self-test waits
for blocks that start 20 ticks after each step). No wall-clock assert.

- A healthy chain passes: gain within 1 +- 0.03, offset within +-50 mV, linearity
  within 30 mV. On the bench each read-back level is also checked against the
  amplifier model of hil_tests/support/amplifier.py (an independent Python model of
  the DAC -> stage chain) within 5 mV.
- Each fault of the output chain fails it with the figure that names it: an open
  read-back wire (gain ~0), an amplifier with 10 % too much gain (gain ~1.10), an
  output offset of +0.15 V (offset ~+0.15 V). These need the bench's fault injection;
  on a rig they skip and name the manual step.
- `loopback` is read-only: arguments get E_ARG and change nothing; with the output
  OFF it reads 0 V.
"""

from __future__ import annotations

import pytest
from meeso import contract
from meeso.errors import ArgumentError
from meeso.tools.selftest import SelftestLimits, selftest

from .support.amplifier import Amplifier
from .support.dut import Dut

pytestmark = pytest.mark.rig_loopback

LIMITS = SelftestLimits()


def _run(dut: Dut) -> object:
    result = selftest(dut.rig, steps=13, span_v=3.0)
    assert dut.rig.status().mode == "off", "the self-test must leave the output OFF"
    for p in result.points:
        print(
            f"  dc {p.commanded_v:+.2f} V code {p.dac_code:4d} expected {p.expected_v:+.4f} "
            f"measured {p.measured_v:+.4f}"
        )
    print(
        f"gain {result.gain:.4f} offset {result.offset_v:+.4f} V "
        f"linearity {result.linearity_v:.4f} V -> {'PASS' if result.passed else 'FAIL'}"
    )
    return result


def test_rig_loopback_selftest_passes_on_a_healthy_chain(dut: Dut) -> None:
    result = _run(dut)
    assert result.passed, result.failures
    assert len(result.points) == 13
    assert min(p.commanded_v for p in result.points) == -3.0
    assert max(p.commanded_v for p in result.points) == 3.0
    assert all(abs(p.expected_v) <= contract.HARD_LIMIT_V for p in result.points)
    if dut.bench is not None:
        amp = Amplifier()
        for p in result.points:
            truth = float(amp.static_volts(p.dac_code))
            assert p.measured_v == pytest.approx(truth, abs=0.005), p


FAULTS = {
    # fault: (what fails, the figure expected)
    "loop_open": ("gain", 0.0),
    "amp_gain": ("gain", 1.10),
    "amp_offset": ("offset", 0.15),
}


@pytest.mark.bench_only("loopback-fault")
@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_rig_loopback_selftest_fails_with_each_chain_fault(dut: Dut, fault: str) -> None:
    bench = dut.require_bench("loopback-fault")
    bench.inject_fault(fault, True)
    try:
        result = _run(dut)
    finally:
        bench.inject_fault(fault, False)
    assert not result.passed, f"{fault}: the self-test passed"
    what, figure = FAULTS[fault]
    assert any(f.startswith(what) for f in result.failures), result.failures
    value = result.gain if what == "gain" else result.offset_v
    assert value == pytest.approx(figure, abs=0.01)
    # the fault changed the measurement, not the drive: the codes span the healthy run's range
    assert result.points[0].dac_code <= 2 and result.points[-1].dac_code >= 4093


def test_rig_loopback_is_read_only_and_reads_zero_when_off(dut: Dut) -> None:
    dut.rig.dc(1.5)
    dut.wait_ticks(5)
    before = dut.rig.status()
    with pytest.raises(ArgumentError):
        dut.rig.request("loopback 1")
    after = dut.rig.status()
    assert (after.mode, after.dac_code) == (before.mode, before.dac_code)
    if dut.bench is not None:
        assert dut.bench.ipmc_volts() == pytest.approx(
            float(Amplifier().static_volts(after.dac_code)), abs=1e-4
        )
    dut.rig.off()
    start = dut.rig.ping()
    dut.wait_ticks(150)
    reply = dut.rig.request("loopback")
    assert reply.get_int("n") == contract.LOOPBACK_BLOCK_TICKS
    assert reply.get_int("tick") - reply.get_int("n") + 1 > start
    assert abs(reply.get_float("volts")) < LIMITS.offset_v
