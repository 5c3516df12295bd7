"""Calibration in flash from the host: `Rig.save()`, `meeso params --save`, and the
`status` flag, against the native firmware on the virtual bench (whose emulated
flash survives a device reset, as the Due's does)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import meeso
import pytest
from meeso.errors import CalSaveError
from meeso.vbench import VirtualBench

if TYPE_CHECKING:
    from conftest import Cli


def test_rig_save_survives_a_reset_and_status_says_so(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        st = rig.status()
        assert (st.cal, st.cal_seq) == ("defaults", 0)
        rig.set("cal.zero_rad", 0.75)
        rig.set("cal.w_xy", 0.0001)
        rig.output_calibration(150, -2.8, 3950, 2.9)
        rig.set("sine.amplitude_v", 1.25)  # not part of the calibration
        assert rig.save() == 1
        assert (rig.status().cal, rig.status().cal_seq) == ("flash", 1)
        rig.reset()
        assert rig.get("cal.zero_rad") == 0.75 and rig.get("cal.w_xy") == 0.0001
        assert rig.get("out.cal_code_a") == 150 and rig.get("out.cal_volts_b") == 2.9
        assert rig.get("sine.amplitude_v") == 3  # the default again: only calibration is stored
        st = rig.status()
        assert (st.cal, st.cal_seq) == ("flash", 1)
        assert rig.save() == 2  # the next record


def test_rig_save_is_refused_while_the_output_is_on(bench: VirtualBench) -> None:
    with meeso.connect(bench.port) as rig:
        rig.set("cal.zero_rad", 0.5)
        rig.dc(0.5)
        with pytest.raises(CalSaveError) as exc:
            rig.save()
        assert exc.value.code == 10 and "mode=dc" in exc.value.detail
        assert "send `off` first" in str(exc.value)  # the contract's hint reaches people
        rig.off()
        assert rig.status().cal == "defaults"  # nothing was written
        rig.reset()
        assert rig.get("cal.zero_rad") == 0


def test_cli_params_save(cli: Cli) -> None:
    assert cli("set", "cal.zero_rad", "-0.4").code == 0
    r = cli("params", "--save", "--json")
    assert r.code == 0, r.err
    assert r.json() == {"cal_seq": 1}
    human = cli("status")
    assert "calibration from flash (record 1)" in human.out
    assert cli("reset").code == 0
    got = cli("get", "cal.zero_rad", "--json").json()["value"]
    assert got == -0.4
    assert cli("status", "--json").json()["cal"] == "flash"
    assert cli("dc", "1").code == 0
    refused = cli("params", "--save")
    assert refused.code == 1 and "E_SAVE" in refused.err
    assert cli("params", "--save", "--offline").code == 2


def test_cli_calibrate_output_save(cli: Cli) -> None:
    r = cli("calibrate", "output", "--measured=-1.9,2.1", "--save", "--json")
    assert r.code == 0, r.err
    d = r.json()
    assert d["cal_seq"] == 1 and d["volts_a"] == -1.9
    assert cli("reset").code == 0
    assert cli("get", "out.cal_volts_a", "--json").json()["value"] == -1.9
    assert cli("get", "out.cal_code_b", "--json").json()["value"] == d["code_b"]
    assert cli("calibrate", "zero", "--dry-run", "--save").code == 2  # nothing written to store
