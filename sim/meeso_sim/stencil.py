"""The reduced model's finite-difference stencil on the two foot pitches, one definition for
GaitModel's Newton step (gait.py) and the coupled stepper (gait_coupled.py), which expand the
same energy."""

from __future__ import annotations

import numpy as np

FD_RAD = 2e-4  # finite-difference step on a foot pitch
# offsets (th1, th2) in units of FD_RAD: centre, ±1 on each pitch, the four corners
PITCH_STENCIL = np.array(
    [[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]], dtype=float
)
