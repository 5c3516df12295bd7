"""Point-dipole magnetics, vectorised over any leading shape (arrays end in a 3-vector, SI).

Eq. 1: B = μ0/(4π) (3 (m·r̂) r̂ − m) / |r|³, r from the source to the field point.
Eq. 2: F = ∇(m₂·B₁), evaluated analytically (the field is curl-free away from the source).
Eq. 3: T = m₂ × B₁.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .params import MU0

Array = npt.NDArray[np.float64]
_K = MU0 / (4.0 * np.pi)


def _dot(a: Array, b: Array) -> Array:
    return np.einsum("...i,...i->...", a, b)


def dipole_field(m_src: Array, r_src: Array, point: Array) -> Array:
    """Field (T) of dipole m_src (A·m²) at r_src, seen at point (m)."""
    r = np.asarray(point, dtype=float) - np.asarray(r_src, dtype=float)
    m = np.asarray(m_src, dtype=float)
    r2 = _dot(r, r)
    inv_r5 = r2**-2.5
    mr = _dot(m, r)
    return _K * (3.0 * mr[..., None] * r - m * r2[..., None]) * inv_r5[..., None]


def dipole_gradient(m_src: Array, r_src: Array, point: Array) -> Array:
    """Gradient tensor G[..., i, j] = ∂B_i/∂r_j (T/m); symmetric and traceless."""
    r = np.asarray(point, dtype=float) - np.asarray(r_src, dtype=float)
    m = np.asarray(m_src, dtype=float)
    r2 = _dot(r, r)
    mr = _dot(m, r)
    inv_r5 = (r2**-2.5)[..., None, None]
    inv_r7 = (r2**-3.5)[..., None, None]
    eye = np.eye(3)
    term = (
        m[..., :, None] * r[..., None, :]
        + r[..., :, None] * m[..., None, :]
        + mr[..., None, None] * eye
    )
    rr = r[..., :, None] * r[..., None, :]
    return _K * (3.0 * term * inv_r5 - 15.0 * mr[..., None, None] * rr * inv_r7)


def dipole_force(m_src: Array, r_src: Array, m_tgt: Array, r_tgt: Array) -> Array:
    """Force (N) on dipole m_tgt at r_tgt from dipole m_src at r_src (Eq. 2)."""
    grad = dipole_gradient(m_src, r_src, r_tgt)
    return np.einsum("...i,...ij->...j", np.asarray(m_tgt, dtype=float), grad)


def dipole_torque(m_src: Array, r_src: Array, m_tgt: Array, r_tgt: Array) -> Array:
    """Torque (N·m) on dipole m_tgt about its own centre (Eq. 3)."""
    return np.cross(np.asarray(m_tgt, dtype=float), dipole_field(m_src, r_src, r_tgt))


def dipole_energy(m_src: Array, r_src: Array, m_tgt: Array, r_tgt: Array) -> Array:
    """Interaction energy U = −m_tgt·B_src(r_tgt) (J)."""
    return -_dot(np.asarray(m_tgt, dtype=float), dipole_field(m_src, r_src, r_tgt))
