"""The analytic dipole field, force and torque against magpylib (an independent code)."""

from __future__ import annotations

import magpylib as mp
import numpy as np
import pytest
from meeso_sim.magnetics import dipole_energy, dipole_field, dipole_force, dipole_torque

RNG = np.random.default_rng(7)
CASES = [
    (RNG.normal(0, 30, 3), RNG.normal(0, 0.01, 3), RNG.normal(0, 0.3, 3), RNG.normal(0, 0.08, 3))
    for _ in range(8)
]


@pytest.mark.parametrize(("m_src", "r_src", "m_tgt", "r_tgt"), CASES)
def test_field_matches_magpylib_dipole(m_src, r_src, m_tgt, r_tgt) -> None:
    src = mp.misc.Dipole(moment=m_src, position=r_src)
    expected = src.getB(r_tgt)
    got = dipole_field(m_src, r_src, r_tgt)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize(("m_src", "r_src", "m_tgt", "r_tgt"), CASES)
def test_force_and_torque_match_magpylib_getft(m_src, r_src, m_tgt, r_tgt) -> None:
    src = mp.misc.Dipole(moment=m_src, position=r_src)
    tgt = mp.misc.Dipole(moment=m_tgt, position=r_tgt)
    force, torque = mp.getFT(src, tgt, pivot=r_tgt)  # torque about the target's own centre
    scale_f = np.abs(force).max()
    np.testing.assert_allclose(
        dipole_force(m_src, r_src, m_tgt, r_tgt), force, rtol=1e-5, atol=1e-6 * scale_f
    )
    np.testing.assert_allclose(
        dipole_torque(m_src, r_src, m_tgt, r_tgt),
        torque,
        rtol=1e-6,
        atol=1e-9 * np.abs(torque).max(),
    )


def test_force_is_minus_gradient_of_energy() -> None:
    m_src, r_src = np.array([3.0, -1.0, 2.0]), np.zeros(3)
    m_tgt, r = np.array([0.1, 0.3, -0.2]), np.array([0.04, -0.03, 0.05])
    h = 1e-7
    grad = np.array(
        [
            (
                dipole_energy(m_src, r_src, m_tgt, r + h * e)
                - dipole_energy(m_src, r_src, m_tgt, r - h * e)
            )
            / (2 * h)
            for e in np.eye(3)
        ]
    )
    np.testing.assert_allclose(dipole_force(m_src, r_src, m_tgt, r), -grad, rtol=1e-5)


def test_vectorised_over_leading_axes() -> None:
    m = RNG.normal(0, 1, (4, 5, 3))
    p = RNG.normal(0, 0.1, (4, 5, 3))
    out = dipole_field(m, np.zeros(3), p)
    assert out.shape == (4, 5, 3)
    np.testing.assert_allclose(out[2, 3], dipole_field(m[2, 3], np.zeros(3), p[2, 3]))
