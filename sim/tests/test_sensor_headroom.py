"""The placement bound the firmware's headroom check relies on.

firmware/tests/test_mlx90393_datasheet.cpp (DefaultRangeHasTwiceTheHeadroomOfThePlacementField)
checks that the default sensor.range_ut gives a full scale of at least twice 1800 uT per axis
on a real MLX90393 (datasheet sensitivity table and output range). This keeps the simulated
placement (docs/simulation.md) inside that 1800 uT, so the two cannot drift apart.
"""

from __future__ import annotations

import numpy as np
from meeso_sim.sensor import SensorGeometry

PLACEMENT_BOUND_UT = 1800.0  # the figure the firmware test uses


def test_chip_x_and_y_stay_under_the_bound_the_firmware_test_assumes() -> None:
    angles = np.linspace(0.0, 2.0 * np.pi, 3600, endpoint=False)
    b = SensorGeometry().field_ut(angles)
    peak = np.abs(b[:, :2]).max(axis=0)
    assert (peak < PLACEMENT_BOUND_UT).all(), peak
    # Not vacuous: the field uses a good part of the bound.
    assert peak.max() > 0.5 * PLACEMENT_BOUND_UT, peak
