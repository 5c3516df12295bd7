"""Calibration in flash (docs/calibration.md): `save` stores cal.* and out.cal_*,
a device reset boots on them and `status` says cal=flash with the record's
sequence number; `save` is refused (E_SAVE) while the output is not OFF and then
writes nothing. On a rig this writes the board's flash twice: the test's
calibration, then the one found at the start (so the rig keeps its own, now
stored).
"""

from __future__ import annotations

import pytest
from meeso.device.rig import OUTPUT_CAL_NAMES
from meeso.errors import CalSaveError

from .support.dut import Dut
from .support.phase import CAL_NAMES, device_calibration


def _output_calibration(dut: Dut) -> tuple[int, float, int, float]:
    a, va, b, vb = (dut.rig.get(n) for n in OUTPUT_CAL_NAMES)
    return int(a), float(va), int(b), float(vb)


def test_saved_calibration_survives_a_reset(dut: Dut) -> None:
    rig = dut.rig
    rig.off()
    found_cal = device_calibration(rig)
    found_out = _output_calibration(dut)
    before = rig.status()
    try:
        zero = 0.5 if abs(found_cal["zero_rad"] - 0.5) > 0.1 else -0.5
        rig.set("cal.zero_rad", zero)
        code_a, volts_a, code_b, volts_b = found_out
        rig.output_calibration(code_a, volts_a - 0.01, code_b, volts_b + 0.01)
        want_cal = device_calibration(rig)
        want_out = _output_calibration(dut)
        seq = rig.save()
        if before.cal == "flash":
            assert seq == before.cal_seq + 1, "a save takes the next sequence number"
        elif dut.bench is not None:
            assert seq == 1, "the bench's flash starts blank"
        rig.reset()
        assert device_calibration(rig) == want_cal, "the boot did not load the saved cal.*"
        assert _output_calibration(dut) == want_out, "the boot did not load the saved out.cal_*"
        st = rig.status()
        assert (st.cal, st.cal_seq) == ("flash", seq)
        assert st.mode == "off"
    finally:
        # Put the found calibration back, in the running config and in flash.
        rig.off()
        for name in CAL_NAMES:
            rig.set(f"cal.{name}", found_cal[name])
        rig.output_calibration(*found_out)
        if dut.bench is None:
            rig.save()


def test_save_is_refused_unless_off_and_writes_nothing(dut: Dut) -> None:
    rig = dut.rig
    rig.off()
    before = rig.status()
    found_zero = float(rig.get("cal.zero_rad"))
    try:
        rig.set("cal.zero_rad", found_zero + 0.25 if found_zero < 6.0 else found_zero - 0.25)
        rig.dc(0.0)  # an energised mode, at 0 V
        with pytest.raises(CalSaveError) as exc:
            rig.save()
        assert "mode=dc" in exc.value.detail
        rig.off()
        st = rig.status()
        assert (st.cal, st.cal_seq) == (before.cal, before.cal_seq), "a refused save wrote"
        rig.reset()
        assert float(rig.get("cal.zero_rad")) == found_zero, (
            "the boot found a calibration nobody saved"
        )
    finally:
        rig.off()
        rig.set("cal.zero_rad", found_zero)
