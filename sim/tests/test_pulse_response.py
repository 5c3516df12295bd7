"""The pulse laws are where they say, and the gains are paired differences."""

from __future__ import annotations

import numpy as np
import pytest
from meeso.table_law import table_volts
from meeso_sim.pulse_response import pulse_law, response

THETA_DEG = np.arange(0.0, 360.0, 0.01)


@pytest.mark.parametrize("centre_deg", [0.0, 45.0, 137.0, 315.0])
def test_a_pulse_is_90_degrees_wide_at_half_height_around_its_centre(centre_deg: float) -> None:
    law = pulse_law(centre_deg)
    v = table_volts(law.table_mv, np.radians(THETA_DEG), law.phase_deg)
    on = THETA_DEG[v >= 1.5]
    # the on-window's angles relative to the centre, wrapped to ±180°
    rel = (on - centre_deg + 180.0) % 360.0 - 180.0
    assert rel.min() == pytest.approx(-45.0, abs=0.02)
    assert rel.max() == pytest.approx(45.0, abs=0.02)
    assert v.max() == pytest.approx(3.0) and v.min() == 0.0
    assert v.mean() == pytest.approx(3.0 * 90.0 / 360.0, abs=1e-3)  # symmetric ramps


def test_a_pulse_wider_than_the_table_is_refused() -> None:
    with pytest.raises(ValueError, match="pulse needs"):
        pulse_law(0.0, width_deg=400.0)


def test_a_zero_volt_pulse_gains_exactly_nothing_on_the_same_trials() -> None:
    r = response("reduced", 2, duration_s=4.5, amplitude_v=0.0)
    assert r["speed_0v_mm_s"]["mean"] > 1.0  # the robot walks: the gains are not 0 / 0
    assert {g["mean"] for g in r["gain_pct"].values()} == {0.0}
