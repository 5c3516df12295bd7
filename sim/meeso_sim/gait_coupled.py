"""The reduced model's default stepper: the feet's pitches and the robot's position in one
implicit step, with Coulomb friction at each foot's contact (docs/simulation.md §1).

Generalised coordinates q = (th1, th2, X): the two foot pitches and the mean of the foot
centres. The foot centres sit at X -/+ dx(th1, th2)/2 (the strip is inextensible) and at the
heights centre_z(th); each foot's anchor (where its contact point would be if it rolled back
to flat) is its centre minus Geometry.anchor_offset(th). A foot whose anchor does not move
rolls on its contact; one whose anchor moves slides, and the friction there acts at the
contact, so a sliding foot spins about its centre under the friction's moment (the 3D
model's feet do, docs/simulation.md §9). Which foot sticks and which slides is not picked
from candidates: it is the solution of the step.

Each step minimises, over the step y = q_new - q_base,

    1/2 (y - h v)' (M/h²) (y - h v) + U_quad(y) + 1/2 y' (C/h) y + sum_i c_i |l_i · y|

(BDF2: q_base, v and h = 2 dt/3 from the last two steps; the first step is implicit Euler),
where M is the kinetic-energy matrix of the two feet (their masses, with their centres'
horizontal and vertical motion, and their pitch inertia about their centres), U_quad the
potential energy's quadratic model from GaitModel's 3 x 3 stencil, C the pitch damping and
the medium's drag on the foot centres, l_i the slip of contact i per unit step (rear foot,
front foot, a sagging strip's middle) and c_i = mu_i N_i its friction capacity. The problem
is convex; its dual is a box-constrained QP in the three friction forces, solved by projected
Gauss-Seidel warm-started from the last step. The normal forces come from the robot's
quasi-static balance where the energy is expanded (GaitModel.normal_forces), or with
params.normal_forces = "dynamic" from its dynamic balance: the feet's inertial forces and
couples (d'Alembert) join the loads, from their accelerations over the last three steps.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from .magnet import MagnetTrials
from .params import SimParams
from .stencil import FD_RAD, PITCH_STENCIL

Array = npt.NDArray[np.float64]


class SteppedModel(Protocol):
    """What the stepper needs of the reduced model (gait.GaitModel): its parameters, its
    geometry, its masses and drags, its potential energy and its loads."""

    p: SimParams
    geo: Any  # gait.Geometry
    slide_mass_kg: float
    pitch_inertia_cm_kg_m2: float
    drag_rear_n_s_m: float
    drag_front_n_s_m: float

    def energy(
        self,
        th1: Array,
        th2: Array,
        x: Array,
        m_a: Array,
        r_a: Array,
        moment: Array,
        sh: Any = None,
    ) -> Array: ...

    def settle(self, th: Array, x: Array, m_a: Array, r_a: Array, moment: Array) -> Array: ...

    def normal_forces(
        self,
        th: Array,
        x: Array,
        m_a: Array,
        r_a: Array,
        sh: Any = None,
        accel: tuple[Array, ...] | None = None,
    ) -> tuple[Array, Array, Array, Array]: ...


FD_X_M = 1e-5  # finite-difference step along X for the actuator's pull
MAX_STEP_RAD = 0.1  # trust radius: no foot pitches by more in one step (guard only)
PGS_SWEEPS = 3  # solve_friction's default sweeps (the stepper takes params.friction_sweeps)
# stencil offsets (th1, th2, X): GaitModel's 3 x 3 pitch stencil at X, then X +- FD_X_M
_STENCIL = np.vstack(
    [
        np.column_stack([PITCH_STENCIL, np.zeros(len(PITCH_STENCIL))]),
        [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]],
    ]
) * np.array([FD_RAD, FD_RAD, FD_X_M])


def solve_friction(
    a: Array, r: Array, lmat: Array, cap: Array, lam: Array, sweeps: int | None = None
) -> tuple[Array, Array]:
    """argmin_y 1/2 y'Ay + r'y + sum_i cap_i |l_i · y| for each row (A: (n, 3, 3) positive
    definite, r: (n, 3), lmat: (n, 3, k) the l_i as columns, cap: (n, k) >= 0).

    The dual: y = -A^-1 (r + L lam) with |lam_i| <= cap_i minimising
    1/2 (r + L lam)' A^-1 (r + L lam); lam_i is the friction force of contact i (against
    its slip). Returns (y, lam); lam (n, k) is the warm start and is not modified."""
    ai = np.linalg.inv(a)
    ail = ai @ lmat
    d = np.einsum("nki,nkj->nij", lmat, ail)  # L' A^-1 L
    e = np.einsum("nki,nk->ni", ail, r)  # L' A^-1 r
    k = lam.shape[1]
    sweeps = PGS_SWEEPS if sweeps is None else sweeps
    lams = [np.minimum(np.maximum(lam[:, i], -cap[:, i]), cap[:, i]) for i in range(k)]
    rows = [[d[:, i, j] for j in range(k)] for i in range(k)]
    inv_dii = [1.0 / d[:, i, i] for i in range(k)]
    es = [e[:, i] for i in range(k)]
    caps = [cap[:, i] for i in range(k)]
    for _ in range(sweeps):
        for i in range(k):
            gi = es[i]
            for j in range(k):
                gi = gi + rows[i][j] * lams[j]
            lams[i] = np.minimum(np.maximum(lams[i] - gi * inv_dii[i], -caps[i]), caps[i])
    lam = np.stack(lams, axis=1)
    y = -np.einsum("nij,nj->ni", ai, r + np.einsum("nij,nj->ni", lmat, lam))
    return y, lam


def _derivative(f: Callable[[Array], Array], th: Array) -> Array:
    """df/dth elementwise, by one call of f on both sides."""
    both = f(np.concatenate([th + FD_RAD, th - FD_RAD], axis=-1))
    k = th.shape[-1]
    return (both[..., :k] - both[..., k:]) / (2 * FD_RAD)


def _foot_states(geo: Any, th: Array, x: Array) -> tuple[Array, ...]:
    """(x1, z1, th1, x2, z2, th2): both feet's centres and pitches."""
    dx = geo.shape(th[:, 0], th[:, 1]).dx
    return (
        x - 0.5 * dx,
        geo.centre_z(th[:, 0]),
        th[:, 0],
        x + 0.5 * dx,
        geo.centre_z(th[:, 1]),
        th[:, 1],
    )


def run_coupled(
    model: SteppedModel,
    t_s: Array,
    magnet_angle_rad: Array,
    moment_n_m: Array,
    trials: MagnetTrials,
    start_x_m: Array,
    rng: np.random.Generator,
    mu: Array,
    stop_x_mm: float | None,
    on_step: Callable[[int], None] | None,
    actuator: Callable[[int], tuple[Array, Array]],
    record: Callable[[int, npt.NDArray[np.intp], Array, Array, Array, Array], None],
) -> int:
    """Step every trial over t_s; record(k, rows, th, x, n1, n2) after each step for the
    trials still running (rows; n1, n2 the normal forces the step used). mu (n, 2) is each foot's
    friction coefficient. A trial past stop_x_mm is no longer stepped (its caller holds its
    last state); the run ends when none is left. Returns the number of steps taken."""
    p = model.p
    geo = model.geo
    n, steps = magnet_angle_rad.shape
    dt = float(t_s[1] - t_s[0]) if steps > 1 else p.dt_gait_s
    m = model.slide_mass_kg
    i_cm = model.pitch_inertia_cm_kg_m2
    c_pitch = p.foot.pitch_damping_n_m_s
    drag = (model.drag_rear_n_s_m, model.drag_front_n_s_m)
    mu_body = 0.5 * (mu[:, 0] + mu[:, 1])

    x = np.asarray(start_x_m, dtype=float).copy()
    m_a, r_a = actuator(0)
    th = model.settle(np.zeros((n, 2)), x, m_a, r_a, moment_n_m[:, 0])
    v = np.zeros((n, 3))
    q_prev = v_prev = None
    lam = np.zeros((n, 3))
    n1, n2, _, _ = model.normal_forces(th, x, m_a, r_a)
    rows = np.arange(n)
    dynamic = p.normal_forces == "dynamic"
    sweeps = p.friction_sweeps
    hist: list[tuple[Array, ...]] = []  # the last three steps' _foot_states
    record(0, rows, th, x, n1, n2)
    for k in range(1, steps):
        m_a, r_a = actuator(k)
        m_a, r_a = m_a[rows], r_a[rows]
        q = np.empty((len(x), 3))
        q[:, :2], q[:, 2] = th, x
        if q_prev is None or v_prev is None:
            qb, vh, h = q, v, dt  # implicit Euler to start BDF2
        else:
            qb, vh, h = (4.0 * q - q_prev) / 3.0, (4.0 * v - v_prev) / 3.0, 2.0 * dt / 3.0
        q_prev, v_prev = q, v
        lin = qb + vh * h  # where the energy is expanded
        s = _STENCIL
        st1, st2 = lin[:, 0:1] + s[None, :, 0], lin[:, 1:2] + s[None, :, 1]
        sh = geo.shape(st1, st2)
        e = model.energy(
            st1,
            st2,
            lin[:, 2:3] + s[None, :, 2],
            m_a[:, None, :],
            r_a[:, None, :],
            moment_n_m[rows, k][:, None],
            sh,
        )
        # the normal forces (and so the friction capacities) where the energy is expanded;
        # "dynamic": with the feet's inertial loads, their accelerations from the last three
        # steps (so two steps late: an explicit estimate keeps the step's problem convex)
        accel = None
        if dynamic and len(hist) == 3:
            h0, h1, h2 = hist
            accel = tuple((h2[j] - 2.0 * h1[j] + h0[j]) / dt**2 for j in range(6))
        n1, n2, nb, _ = model.normal_forces(
            lin[:, :2], lin[:, 2], m_a, r_a, sh.column(0), accel=accel
        )
        hh = FD_RAD
        g1 = (e[:, 1] - e[:, 2]) / (2 * hh)
        g2 = (e[:, 3] - e[:, 4]) / (2 * hh)
        gx = (e[:, 9] - e[:, 10]) / (2 * FD_X_M)
        h11 = (e[:, 1] - 2 * e[:, 0] + e[:, 2]) / (hh * hh)
        h22 = (e[:, 3] - 2 * e[:, 0] + e[:, 4]) / (hh * hh)
        h12 = (e[:, 5] - e[:, 6] - e[:, 7] + e[:, 8]) / (4 * hh * hh)
        # kinematics where the energy is expanded, from the same stencil: d(dx)/dth, the
        # centres' heights and the anchors' offsets. The foot centres' x are X -/+ dx/2, so
        # d(x_rear)/dq = (-dx1/2, -dx2/2, 1) and d(x_front)/dq = (dx1/2, dx2/2, 1).
        nn = len(x)
        dx1 = (sh.dx[:, 1] - sh.dx[:, 2]) / (2 * hh)
        dx2 = (sh.dx[:, 3] - sh.dx[:, 4]) / (2 * hh)
        zp1 = (sh.z1[:, 1] - sh.z1[:, 2]) / (2 * hh)
        zp2 = (sh.z2[:, 3] - sh.z2[:, 4]) / (2 * hh)
        op = _derivative(geo.anchor_offset, lin[:, :2])
        # A = M/h² + H + C/h (M: both feet's masses and pitch inertias; C: the pitch damping
        # and the medium's drag on the foot centres), by entries; it is symmetric
        m_h2, c_h = m / h**2, 1.0 / h
        d_sum, d_diff = drag[0] + drag[1], drag[1] - drag[0]
        i11 = m_h2 * (0.5 * dx1 * dx1 + zp1 * zp1) + i_cm / h**2 + h11
        i22 = m_h2 * (0.5 * dx2 * dx2 + zp2 * zp2) + i_cm / h**2 + h22
        i12 = m_h2 * 0.5 * dx1 * dx2 + h12
        i33 = 2.0 * m_h2
        a = np.empty((nn, 3, 3))
        a[:, 0, 0] = i11 + c_h * (0.25 * d_sum * dx1 * dx1 + c_pitch)
        a[:, 1, 1] = i22 + c_h * (0.25 * d_sum * dx2 * dx2 + c_pitch)
        a[:, 2, 2] = i33 + c_h * d_sum
        a[:, 0, 1] = a[:, 1, 0] = i12 + c_h * 0.25 * d_sum * dx1 * dx2
        a[:, 0, 2] = a[:, 2, 0] = c_h * 0.5 * d_diff * dx1
        a[:, 1, 2] = a[:, 2, 1] = c_h * 0.5 * d_diff * dx2
        # an indefinite pitch block (beyond a snap-through) is shifted to positive definite
        b11, b22, b12 = a[:, 0, 0], a[:, 1, 1], a[:, 0, 1]
        half_tr = 0.5 * (b11 + b22)
        lam_min = half_tr - np.sqrt((0.5 * (b11 - b22)) ** 2 + b12 * b12)
        scale = np.abs(half_tr) + 1e-30
        shift = np.where(lam_min > 1e-3 * scale, 0.0, 1e-2 * scale - lam_min)
        a[:, 0, 0] += shift
        a[:, 1, 1] += shift
        # r = g - (M/h² + H)(h v)
        w1, w2, w3 = h * vh[:, 0], h * vh[:, 1], h * vh[:, 2]
        r = np.empty((nn, 3))
        r[:, 0] = g1 - (i11 * w1 + i12 * w2)
        r[:, 1] = g2 - (i12 * w1 + i22 * w2)
        r[:, 2] = gx - i33 * w3
        # slip of each contact per unit step (columns): the rear and front anchors (the
        # centre's motion less its rolling), the strip's middle
        lmat = np.zeros((nn, 3, 3))
        lmat[:, 0, 0] = -0.5 * dx1 - op[:, 0]
        lmat[:, 1, 0] = -0.5 * dx2
        lmat[:, 0, 1] = 0.5 * dx1
        lmat[:, 1, 1] = 0.5 * dx2 - op[:, 1]
        lmat[:, 2, :] = 1.0
        cap = np.empty((nn, 3))
        cap[:, 0] = mu[:, 0] * geo.wedge(lin[:, 0]) * np.maximum(n1, 0.0)
        cap[:, 1] = mu[:, 1] * geo.wedge(lin[:, 1]) * np.maximum(n2, 0.0)
        cap[:, 2] = mu_body * np.maximum(nb, 0.0)
        if np.any(cap[:, 2] > 0.0):
            y, lam = solve_friction(a, r, lmat, cap, lam, sweeps)
        else:  # no strip on the floor anywhere: two contacts
            y, lam2 = solve_friction(a, r, lmat[:, :, :2], cap[:, :2], lam[:, :2], sweeps)
            lam = np.zeros((len(x), 3))
            lam[:, :2] = lam2
        big = np.abs(y[:, :2]).max(axis=1)
        y = y * np.minimum(1.0, MAX_STEP_RAD / np.maximum(big, 1e-15))[:, None]
        v = y / h
        q_new = qb + y
        th, x = q_new[:, :2].copy(), q_new[:, 2].copy()
        if dynamic:
            hist.append(_foot_states(geo, th, x))
            del hist[:-3]
        record(k, rows, th, x, n1, n2)
        if k % 50 == 0:
            if on_step is not None:
                on_step(k)
            if stop_x_mm is not None:
                keep = x * 1e3 <= stop_x_mm
                if not np.any(keep):
                    return k + 1
                if not np.all(keep):
                    rows = rows[keep]
                    hist[:] = [tuple(a[keep] for a in hh) for hh in hist]
                    th, x, v, lam, mu = th[keep], x[keep], v[keep], lam[keep], mu[keep]
                    mu_body = mu_body[keep]
                    if q_prev is not None and v_prev is not None:
                        q_prev, v_prev = q_prev[keep], v_prev[keep]
    return steps
