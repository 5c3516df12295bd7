"""Reduced planar, quasi-static gait model: two rocking magnet feet joined by an arc body.

Coordinates (facts sheet §8, docs/simulation.md): x along the trough, z up, floor at z = 0.
Per trial the state is the arch half-angle alpha (foot pitches +alpha rear, -alpha front;
alpha > 0 is an ∩ arch, concave toward the ground) and the two feet's floor anchors a1, a2
(where each foot would be if it rocked back to flat without sliding).

Each step (dt_gait_s): alpha is the local minimum of the potential energy (elastic body with
the IPMC rest curvature, gravity, the actuator-foot and foot-foot dipole energies, the floor
under a sagging body), found on a local grid and refined by one Newton (parabola) step. The
change of anchor separation S(alpha) must then be taken by sliding: Coulomb stick-slip picks
which foot anchors from the normal forces that the actuator's forces and torques leave on
each foot (lift-off when a normal force would be negative). All trials run at once (axis 0).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .magnet import MagnetTrials, dipole_direction
from .params import DEFAULT, MU0, SimParams

Array = npt.NDArray[np.float64]

_K = MU0 / (4 * np.pi)
_GRID = np.linspace(-0.05, 0.05, 11)  # local search window around the last alpha (rad)
_GRID_START = np.linspace(-1.2, 1.2, 241)
_NEWTON_STEPS = 1


@dataclass(frozen=True)
class GaitResult:
    t_s: Array  # (steps,)
    x_mm: Array  # (n, steps) robot position (mean of the foot centres)
    alpha_rad: Array  # (n, steps)
    n_rear_n: Array  # (n, steps) normal forces
    n_front_n: Array
    reached_s: Array  # (n,) time the run was cut at (all beyond stop_x_mm)


def _mag_energy(px: Array, pz: Array, mx: Array, mz: Array, m_a: Array, r_a: Array) -> Array:
    """-m·B_actuator for in-plane foot dipoles (mx, 0, mz) at (px, 0, pz), by components
    (the hot loop of the gait: no stacked 3-vectors)."""
    rx = px - r_a[..., 0]
    ry = -r_a[..., 1]
    rz = pz - r_a[..., 2]
    r2 = rx * rx + ry * ry + rz * rz
    mar = m_a[..., 0] * rx + m_a[..., 1] * ry + m_a[..., 2] * rz
    mr = mx * rx + mz * rz
    mma = mx * m_a[..., 0] + mz * m_a[..., 2]
    return -_K * (3.0 * mar * mr - r2 * mma) / (r2 * r2 * np.sqrt(r2))


def _sinc(a: Array) -> Array:
    """sin(a)/a (cheaper than np.sinc's normalised form; the series below 1e-4)."""
    a = np.asarray(a, dtype=float)
    small = np.abs(a) < 1e-4
    safe = np.where(small, 1.0, a)
    return np.where(small, 1.0 - a * a / 6.0, np.sin(safe) / safe)


def _mag_loads(
    px: Array, pz: Array, mx: Array, mz: Array, m_a: Array, r_a: Array
) -> tuple[Array, Array, Array]:
    """(F_x, F_z, T_y) on an in-plane foot dipole (mx, 0, mz) at (px, 0, pz) from the
    actuator: F = ∇(m·B) (Eq. 2), T = m × B (Eq. 3), by components."""
    rx = px - r_a[..., 0]
    ry = -r_a[..., 1]
    rz = pz - r_a[..., 2]
    r2 = rx * rx + ry * ry + rz * rz
    inv_r5 = 1.0 / (r2 * r2 * np.sqrt(r2))
    max_, may, maz = m_a[..., 0], m_a[..., 1], m_a[..., 2]
    mar = max_ * rx + may * ry + maz * rz
    mr = mx * rx + mz * rz
    mma = mx * max_ + mz * maz
    f = 3.0 * _K * inv_r5
    corr = 5.0 * mar * mr / r2
    fx = f * (mar * mx + mr * max_ + mma * rx - corr * rx)
    fz = f * (mar * mz + mr * maz + mma * rz - corr * rz)
    bx = _K * inv_r5 * (3.0 * mar * rx - max_ * r2)
    bz = _K * inv_r5 * (3.0 * mar * rz - maz * r2)
    return fx, fz, mz * bx - mx * bz


class Geometry:
    """Kinematics of the feet and the arc body (all lengths in m).

    A foot in side view is its 2R x t section with the bottom rounded (the silicone wrap) to
    a radius rho <= t/2: it rolls on that arc without slipping while it pitches, so a pitch
    th lifts its centre to rho + (R - rho) cos th and moves it by -rho th - (R - rho) sin th
    from where its contact point was when flat (its anchor).
    """

    def __init__(self, p: SimParams) -> None:
        self.r = p.foot.radius_m
        self.t = p.foot.thickness_m
        self.rho = p.foot.base_radius_m
        self.lb = p.body.length_m
        self.attach = p.body.attach_height_m

    def chord(self, a: Array) -> Array:
        return self.lb * _sinc(a)

    def centre_z(self, a: Array) -> Array:
        return self.rho + (self.r - self.rho) * np.cos(a)

    def anchor_offset(self, th: Array) -> Array:
        """Foot centre x minus its anchor x for pitch th (rolling on the rounded base)."""
        return -self.rho * th - (self.r - self.rho) * np.sin(th)

    def contact_offset(self, th: Array) -> Array:
        """Foot centre x minus its contact point x."""
        return -(self.r - self.rho) * np.sin(th)

    def anchor_separation(self, a: Array) -> Array:
        return self.chord(a) + self.anchor_offset(a) - self.anchor_offset(-a)

    def penetration(self, a: Array) -> Array:
        """How far a sagging (alpha < 0) body would dip below the floor (m, >= 0)."""
        aa = np.maximum(-a, 1e-9)
        sag = np.where(a < 0, self.lb * (1.0 - np.cos(aa)) / (2.0 * aa), 0.0)
        attach_z = self.attach + self.centre_z(a) - self.r
        return np.maximum(sag - attach_z, 0.0)


class GaitModel:
    def __init__(self, params: SimParams = DEFAULT) -> None:
        self.p = params
        self.geo = Geometry(params)
        self.m = params.foot.moment_am2
        self.w = params.foot.weight_n
        self.ei = params.body.ei_n_m2
        self.k_floor = params.body.floor_stiffness_n_m_rad / (params.body.length_m / 4.0) ** 2

    # ------------------------------------------------------------- energy --
    def energy(self, a: Array, x: Array, m_a: Array, r_a: Array, a_ipmc: Array) -> Array:
        """Potential energy (J); a, x, a_ipmc broadcast together, m_a/r_a end in a 3-vector."""
        g = self.geo
        lb = g.lb
        c, s = np.cos(a), np.sin(a)
        d = g.lb * _sinc(a)
        z = g.rho + (g.r - g.rho) * c
        u = 2.0 * self.ei / lb * (a - a_ipmc) ** 2 + 2.0 * self.w * z
        u = u + _K * self.m**2 / d**3 * (1.0 + c**2)
        pol = float(self.p.rear_foot_polarity) * self.m
        # rear foot m1 = pol (c, 0, s) at x - d/2, front foot m2 = -pol (c, 0, -s) at x + d/2
        u = u + _mag_energy(x - 0.5 * d, z, pol * c, pol * s, m_a, r_a)
        u = u + _mag_energy(x + 0.5 * d, z, -pol * c, pol * s, m_a, r_a)
        pen = g.penetration(a)
        return u + 0.5 * self.k_floor * pen**2

    def _minimise(
        self, a0: Array, grid: Array, x: Array, m_a: Array, r_a: Array, a_ipmc: Array
    ) -> Array:
        """Grid search around a0, then Newton steps (finite differences) kept in the cell."""
        cand = a0[:, None] + grid[None, :]
        u = self.energy(cand, x[:, None], m_a[:, None, :], r_a[:, None, :], a_ipmc[:, None])
        i = np.clip(np.argmin(u, axis=1), 1, len(grid) - 2)
        rows = np.arange(len(a0))
        best = cand[rows, i]
        h = grid[1] - grid[0]
        a = best.copy()
        fd = 1e-5
        offs = np.array([-fd, 0.0, fd])
        for _ in range(_NEWTON_STEPS):
            pts = a[:, None] + offs[None, :]
            e = self.energy(pts, x[:, None], m_a[:, None, :], r_a[:, None, :], a_ipmc[:, None])
            d1 = (e[:, 2] - e[:, 0]) / (2 * fd)
            d2 = (e[:, 2] - 2 * e[:, 1] + e[:, 0]) / fd**2
            step = np.where(d2 > 0, -d1 / np.where(d2 > 0, d2, 1.0), 0.0)
            a = np.clip(a + step, best - h, best + h)
        return a

    # -------------------------------------------------------------- loads --
    def normal_forces(
        self, a: Array, x: Array, m_a: Array, r_a: Array
    ) -> tuple[Array, Array, Array, Array]:
        """(N_rear, N_front, N_body, F_x): floor reactions and the actuator's pull along x."""
        g = self.geo
        half = 0.5 * g.chord(a)
        z = g.centre_z(a)
        pol = float(self.p.rear_foot_polarity) * self.m
        c, s = np.cos(a), np.sin(a)
        x1, x2 = x - half, x + half
        f1x, f1z, t1 = _mag_loads(x1, z, pol * c, pol * s, m_a, r_a)
        f2x, f2z, t2 = _mag_loads(x2, z, -pol * c, pol * s, m_a, r_a)
        c1x = x1 - g.contact_offset(a)
        c2x = x2 - g.contact_offset(-a)
        span = np.maximum(c2x - c1x, 1e-4)
        n_b = self.k_floor * g.penetration(a)
        # moments about the rear contact, y component: (r x F)_y = r_z F_x - r_x F_z
        m_rest = z * (f1x + f2x) - (x1 - c1x) * (f1z - self.w) - (x2 - c1x) * (f2z - self.w)
        m_rest = m_rest + t1 + t2
        n2 = (m_rest - (x - c1x) * n_b) / span
        n1 = 2 * self.w - f1z - f2z - n_b - n2
        return n1, n2, n_b, f1x + f2x

    # --------------------------------------------------------- stick-slip --
    def _slide(
        self,
        ds: Array,
        fx: Array,
        n1: Array,
        n2: Array,
        nb: Array,
        mus: Array,
        muk: Array,
        dt: float,
    ) -> tuple[Array, Array]:
        """Slides (d1, d2) of the two anchors, d2 - d1 = ds, from Coulomb friction."""
        n1 = np.maximum(n1, 0.0)
        n2 = np.maximum(n2, 0.0)
        nb = np.maximum(nb, 0.0)
        cv = self.p.friction.viscous_n_s_m / dt
        k1, k2 = muk[:, 0] * n1, muk[:, 1] * n2
        kb = 0.5 * (muk[:, 0] + muk[:, 1]) * nb
        sds = np.sign(ds)
        # A: rear anchored, front slides ds.  B: front anchored, rear slides -ds.
        react_a = fx - k2 * sds - cv * ds - kb * sds
        react_b = fx + k1 * sds + cv * ds + kb * sds
        ok_a = np.abs(react_a) <= mus[:, 0] * n1
        ok_b = np.abs(react_b) <= mus[:, 1] * n2
        pick_a = ok_a & (~ok_b | (k2 <= k1))
        pick_b = ok_b & ~pick_a
        d1 = np.where(pick_b, -ds, 0.0)
        both = ~(pick_a | pick_b)
        if np.any(both):
            d1 = d1.copy()
            d1[both] = self._both_slide(ds[both], fx[both], k1[both], k2[both], kb[both], cv)
        return d1, d1 + ds

    @staticmethod
    def _both_slide(ds: Array, fx: Array, k1: Array, k2: Array, kb: Array, cv: float) -> Array:
        """Root of h(d) = fx - k1 s(d) - k2 s(d+ds) - kb s(d+ds/2) - cv (2d+ds), s = sign.

        h falls monotonically with jumps at the breakpoints 0, -ds, -ds/2: the root is either
        inside a piece (linear there) or at a breakpoint that h jumps across.
        """
        bps = np.sort(np.stack([np.zeros_like(ds), -ds, -0.5 * ds], axis=1), axis=1)

        def h(d: Array, eps: float) -> Array:
            e = d + eps
            return (
                fx
                - k1 * np.sign(e)
                - k2 * np.sign(e + ds)
                - kb * np.sign(e + 0.5 * ds)
                - cv * (2 * d + ds)
            )

        out = np.full_like(ds, np.nan)
        lo_edges = np.concatenate([np.full((len(ds), 1), -np.inf), bps], axis=1)
        hi_edges = np.concatenate([bps, np.full((len(ds), 1), np.inf)], axis=1)
        for j in range(4):
            lo, hi = lo_edges[:, j], hi_edges[:, j]
            rep = np.where(np.isfinite(lo), lo, hi - 1.0)
            rep = np.where(np.isfinite(hi), 0.5 * (rep + hi), lo + 1.0)
            rep = np.where(np.isfinite(lo) | np.isfinite(hi), rep, 0.0)
            s_sum = k1 * np.sign(rep) + k2 * np.sign(rep + ds) + kb * np.sign(rep + 0.5 * ds)
            d = (fx - s_sum - cv * ds) / (2 * cv)
            ok = np.isnan(out) & (d > lo) & (d < hi)
            out = np.where(ok, d, out)
        for j in range(3):
            b = bps[:, j]
            ok = np.isnan(out) & (h(b, -1e-15) >= 0) & (h(b, 1e-15) <= 0)
            out = np.where(ok, b, out)
        return np.where(np.isnan(out), 0.0, out)

    # ---------------------------------------------------------------- run --
    def run(
        self,
        t_s: Array,
        magnet_angle_rad: Array,
        moment_n_m: Array,
        trials: MagnetTrials,
        start_x_m: Array,
        rng: np.random.Generator,
        *,
        stop_x_mm: float | None = None,
        on_step: Callable[[int], None] | None = None,
        friction_scatter: Array | None = None,
    ) -> GaitResult:
        """Simulate all trials over the gait time grid t_s.

        magnet_angle_rad and moment_n_m are (n, steps): the true magnet angle (with the trial's
        offset) and the IPMC moment. The run stops early once every trial is past stop_x_mm.
        friction_scatter (n, 2) are standard-normal draws for the per-foot friction (so that
        scenarios can share them: paired trials); drawn from rng if None.
        """
        p = self.p
        n, steps = magnet_angle_rad.shape
        dt = float(t_s[1] - t_s[0]) if steps > 1 else p.dt_gait_s
        fr = p.friction
        if friction_scatter is None:
            friction_scatter = rng.standard_normal((n, 2))
        scat = np.clip(1.0 + fr.scatter * friction_scatter, 0.5, 1.5)
        mus, muk = fr.mu_static * scat, fr.mu_kinetic * scat
        lb2ei = p.body.length_m / (2.0 * self.ei)
        geo = self.geo

        out_x = np.full((n, steps), np.nan)
        out_a = np.full((n, steps), np.nan)
        out_n1 = np.full((n, steps), np.nan)
        out_n2 = np.full((n, steps), np.nan)

        def actuator(k: int) -> tuple[Array, Array]:
            ang = magnet_angle_rad[:, k]
            pos = trials.position_m
            if trials.jitter_angle_rad > 0:
                ang = ang + rng.normal(0.0, trials.jitter_angle_rad, n)
                pos = pos + rng.normal(0.0, trials.jitter_pos_m, (n, 3))
            m_a = p.actuator.moment_am2 * dipole_direction(ang, trials.tilt_rad)
            return m_a, pos

        x = np.asarray(start_x_m, dtype=float).copy()
        m_a, r_a = actuator(0)
        a = self._minimise(np.zeros(n), _GRID_START, x, m_a, r_a, moment_n_m[:, 0] * lb2ei)
        for _ in range(3):  # settle on the local grid so an unchanged input keeps alpha still
            a = self._minimise(a, _GRID, x, m_a, r_a, moment_n_m[:, 0] * lb2ei)
        a1 = x - 0.5 * geo.chord(a) - geo.anchor_offset(a)
        a2 = a1 + geo.anchor_separation(a)
        s_prev = geo.anchor_separation(a)
        last = steps
        for k in range(steps):
            if k > 0:
                m_a, r_a = actuator(k)
                a = self._minimise(a, _GRID, x, m_a, r_a, moment_n_m[:, k] * lb2ei)
            s_new = geo.anchor_separation(a)
            n1, n2, nb, fx = self.normal_forces(a, x, m_a, r_a)
            d1, d2 = self._slide(s_new - s_prev, fx, n1, n2, nb, mus, muk, dt)
            a1 += d1
            a2 += d2
            s_prev = s_new
            x = 0.5 * (a1 + geo.anchor_offset(a) + a2 + geo.anchor_offset(-a))
            out_x[:, k] = x * 1e3
            out_a[:, k] = a
            out_n1[:, k] = n1
            out_n2[:, k] = n2
            if k % 50 == 0:
                if on_step is not None:
                    on_step(k)
                if stop_x_mm is not None and np.all(x * 1e3 > stop_x_mm):
                    last = k + 1
                    break
        sl = slice(0, last)
        return GaitResult(
            t_s=np.asarray(t_s[sl]),
            x_mm=out_x[:, sl],
            alpha_rad=out_a[:, sl],
            n_rear_n=out_n1[:, sl],
            n_front_n=out_n2[:, sl],
            reached_s=np.full(n, float(t_s[last - 1])),
        )
