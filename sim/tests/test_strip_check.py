"""The strip's shape coefficients under tension (strip_check.py) against closed forms and
the independent magnetics code."""

from __future__ import annotations

import numpy as np
import pytest
from meeso_sim.magnetics import dipole_force
from meeso_sim.params import DEFAULT
from meeso_sim.strip_check import feet_repulsion_n, strip_coefficients, tension_parameter


def test_without_tension_the_continuous_strip_is_the_arc_and_the_cubic() -> None:
    # arc: E = 2 EI a²/L, L - chord = L a²/6; cubic: E = 6 EI e²/L, L - chord = L e²/10
    np.testing.assert_allclose(strip_coefficients(0.0), (0.5, 0.25, 1.5, 0.15), rtol=1e-4)


def test_the_chain_bends_exactly_under_a_pure_moment_and_tends_to_the_continuous_strip() -> None:
    # N - 1 hinges of (N - 1)EI/L in series are the strip's compliance L/EI (the 3D tip test)
    assert strip_coefficients(0.0, 15)[0] == pytest.approx(0.5, rel=1e-9)
    for x in (0.0, 4.0):
        np.testing.assert_allclose(
            strip_coefficients(x, 800), strip_coefficients(x), rtol=0.01, atol=1e-3
        )
    # rigid end segments: a coarse chain is stiffer in its S mode than the strip
    assert strip_coefficients(0.0, 15)[2] > 1.1 * strip_coefficients(0.0)[2]


def test_tension_straightens_the_middle_and_the_shape_minimises_the_total() -> None:
    x = 4.0
    k_a, q_a, k_s, q_s = strip_coefficients(x)
    assert k_a > 0.5 and q_a < 0.25 and k_s > 1.5 and q_s < 0.15
    # bending + T·shortening per unit end slope, in EI/L: the tensioned shape's is below the
    # free shapes' (each is a trial shape of the same minimisation)
    for (k, q), (k0, q0) in (((k_a, q_a), (0.5, 0.25)), ((k_s, q_s), (1.5, 0.15))):
        assert 4 * k + x * x * 4 * q / 6 < 4 * k0 + x * x * 4 * q0 / 6


def test_the_feet_repulsion_is_the_dipole_force_between_them() -> None:
    d0, force = feet_repulsion_n()
    m = DEFAULT.foot.moment_am2
    rear = np.array([0.0, 0.0, 0.0])
    front = np.array([d0, 0.0, 0.0])
    f = dipole_force(np.array([m, 0.0, 0.0]), rear, np.array([-m, 0.0, 0.0]), front)
    assert f[0] > 0.0  # antiparallel coaxial dipoles repel
    assert force == pytest.approx(float(f[0]), rel=1e-6)
    x = tension_parameter()
    assert x == pytest.approx(DEFAULT.body.length_m * np.sqrt(force / DEFAULT.body.ei_n_m2))
