"""Reduced planar gait model: two magnet feet that pitch independently, joined by an elastic
strip.

Coordinates (docs/simulation.md §1): x along the trough, z up, the trough's bottom line at
z = 0 (a half-cylinder, params.trough; a flat floor if off). Per trial the state is the two
foot pitches th1 (rear) and th2 (front) (a foot's axis direction (cos th, sin th) in the
side view; th1 > 0 > th2 is an ∩ arch, concave toward the ground) and the robot's position.
This module holds the geometry, the potential energy (the strip's bending with the IPMC's
end moments, gravity, each foot's own actuator dipole energy, the foot-foot dipole energy,
the floor under a sagging strip) and the normal forces. The two feet feel unequal actuator
torques (they sit at different places, pitch differently and have opposite polarity), so
the shape has an arch mode and an S mode.

Two steppers (params.foot_dynamics):
- "coupled" (the default, gait_coupled.py): pitches and position in one implicit step with
  Coulomb friction at each foot's contact.
- "rolling" (the previous revisions', in GaitModel.run below): each step (th1, th2) is the
  local minimum of the energy plus the pitch inertia about the contacts, by a predictor and
  damped Newton steps on a 3 x 3 stencil; the change of the feet's anchor separation is then
  taken by sliding, Coulomb stick-slip per foot picking which foot anchors, with the feet's
  momentum in the balance; with shape_friction the shape is held while the weaker anchor's
  static friction can hold it.
All trials run at once (axis 0).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from dataclasses import fields as dc_fields

import numpy as np
import numpy.typing as npt

from .gait_coupled import run_coupled
from .magnet import MagnetTrials, dipole_direction
from .params import DEFAULT, MU0, SimParams
from .stencil import FD_RAD, PITCH_STENCIL

Array = npt.NDArray[np.float64]

_K = MU0 / (4 * np.pi)
_MAX_STEP_RAD = 0.05  # trust radius of one Newton step
_START_ITERS = 40  # Newton steps from flat when the robot is put down
_PITCH_LIMIT_RAD = 1.3  # a foot pitched further would lie on its face (guard only)
_WALL_N_M_PER_RAD = 0.05  # the guard's stiffness: 10x the foot-foot torque scale


@dataclass(frozen=True)
class GaitResult:
    t_s: Array  # (steps,)
    x_mm: Array  # (n, steps) robot position (mean of the foot centres)
    alpha_rad: Array  # (n, steps) arch half-angle (th_rear - th_front) / 2
    pitch_rear_rad: Array  # (n, steps) foot pitches
    pitch_front_rad: Array
    x_rear_mm: Array  # (n, steps) foot centres
    x_front_mm: Array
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


@dataclass(frozen=True)
class Shape:
    """The robot's side-view shape for foot pitches (th1, th2), both feet on the floor."""

    z1: Array  # foot centre heights
    z2: Array
    dx: Array  # front minus rear foot centre, along x
    b1: Array  # strip end slopes relative to its chord (rear, front)
    b2: Array
    chord: Array  # strip chord length
    end1_z: Array  # heights of the strip's two ends (at the clamp ends)
    end2_z: Array
    low1_z: Array  # heights of the clamps' lower outer edges (the floor must stay below)
    low2_z: Array

    def column(self, i: int) -> Shape:
        """The shape of column i of (n, k) pitch arrays."""
        return Shape(*(getattr(self, f.name)[:, i] for f in dc_fields(self)))


class Geometry:
    """Kinematics of the feet, clamps and strip (all lengths in m), as the 3D model's.

    A foot in side view is its 2R x t section with the bottom rounded (the silicone wrap) to
    a radius rho <= t/2: it rolls on that arc without slipping while it pitches, so a pitch
    th lifts its centre to rho + (R - rho) cos th and moves it by -rho th - (R - rho) sin th
    from where its contact point was when flat (its anchor). Each foot carries a rigid clamp
    reaching c = t/2 + clamp length along its axis toward the other foot, holding the strip
    at height z_s above the axis. The strip (length L_b, inextensible) leaves the clamps
    along the foot axes, so its end slopes are the foot pitches minus its chord's slope. Its
    shape family is body.strip_shape (the arc for the arch part, the full sine for the S
    part by default); the chord follows from the length, L_b·sinc(q). In the trough
    (params.trough) a foot pitched beyond th_c stands on its face edge up the walls (see
    __init__).
    """

    def __init__(self, p: SimParams) -> None:
        m3 = p.model3d
        self.r = p.foot.radius_m
        self.t = p.foot.thickness_m
        self.rho = p.foot.base_radius_m
        self.flat = 0.5 * p.foot.thickness_m - p.foot.base_radius_m  # half the flat base
        self.lb = p.body.length_m
        self.clamp = 0.5 * p.foot.thickness_m + m3.clamp_length_m
        self.strip_z = m3.strip_z_m
        self.low_z = m3.strip_z_m - 0.5 * m3.clamp_height_m  # clamp bottom vs the axis
        # strip shape for end slopes b1 = a + e, b2 = -a + e (a arch, e S): bending energy
        # (EI/L)(k_arch (2a)² + k_s (2e)²) and chord L sinc(q), q² = q_arch (2a)² + q_s (2e)²
        if p.body.strip_shape == "sine":
            # half- and full-sine (the pinned strip's first two buckling modes):
            # (pi² EI/4L)(a² + 4e²), chord L (1 - (a² + e²)/4)
            self.k_arch, self.k_s = np.pi**2 / 16, np.pi**2 / 4
            self.q_arch, self.q_s = 1.5 / 4, 1.5 / 4
        elif p.body.strip_shape == "arc_sine":
            # the arc for the arch mode (exact under equal and opposite end moments), the
            # full sine for the S mode
            self.k_arch, self.k_s = 0.5, np.pi**2 / 4
            self.q_arch, self.q_s = 0.25, 1.5 / 4
        elif p.body.strip_shape == "cubic":
            # the cubic with those end slopes (exact arc when e = 0): (2EI/L)(a² + 3e²)
            self.k_arch, self.k_s = 0.5, 1.5
            self.q_arch, self.q_s = 0.25, 0.15
        elif p.body.strip_shape == "arc_blend":
            # the arc for the arch mode; the S mode's stiffness and shortening between the
            # full sine's (share 0) and the cubic's (share 1), body.strip_s_cubic_share
            f = p.body.strip_s_cubic_share
            self.k_arch, self.k_s = 0.5, (1.0 - f) * np.pi**2 / 4 + f * 1.5
            self.q_arch, self.q_s = 0.25, (1.0 - f) * 1.5 / 4 + f * 0.15
        else:
            raise ValueError(
                f"strip_shape {p.body.strip_shape!r}: use arc_blend, arc_sine, cubic or sine"
            )
        # The trough (half-cylinder of radius Rt, docs/simulation.md §1): a foot pitched
        # beyond th_c = atan(w/R), w = sqrt(Rt² - R²), no longer stands on its bottom
        # corner but on two points of its face edge up the trough's sides. Its centre then
        # sits at Rt - (w - t/2)|sin th| and it pitches about the line through those points,
        # at height Rt - w/|sin th|: the lever that turns pitch into travel falls from
        # ~R to ~w·cos²th/sin th + (t/2) sin th [C].
        self.trough = p.trough
        rt = 0.5 * m3.trough_diameter_m
        # in the trough a clamp's or the strip's lower edges (half-width b) meet its wall at
        # Rt - sqrt(Rt² - b²) above the bottom line, not at the bottom [C]
        self.clamp_floor_z, self.strip_floor_z = 0.0, 0.0
        if self.trough:
            self.clamp_floor_z = rt - float(np.sqrt(rt**2 - (0.5 * m3.clamp_width_m) ** 2))
            self.strip_floor_z = rt - float(np.sqrt(rt**2 - (0.5 * m3.strip_width_m) ** 2))
            self.strip_floor_z += 0.5 * m3.strip_thickness_m
        self.w = float(np.sqrt(max(rt * rt - self.r * self.r, 0.0)))
        self.th_c = float(np.arctan2(self.w, self.r))
        self.rt = rt
        if self.trough:
            tc = self.th_c
            sc, cc = np.sin(tc), np.cos(tc)
            z_flat = self.rho + (self.r - self.rho) * cc + self.flat * sc
            # the rounded corner (rho) lowers the flat-floor branch a little: shift the trough
            # branch by the same amount so the height is continuous at th_c
            self.z_shift = z_flat - (rt - (self.w - 0.5 * self.t) * sc)
            self.off_c = -self.rho * tc - (self.r - self.rho) * sc + self.flat * (cc - 1.0)
            self.prim_c = self.w * (np.log(np.tan(0.5 * tc)) + cc) - 0.5 * self.t * cc
            self.cont_c = -(self.r - self.rho) * sc + self.flat * cc
            self.cont_tc = -(self.w - 0.5 * self.t) * cc

    def centre_z(self, th: Array) -> Array:
        a = np.abs(th)
        z = self.rho + (self.r - self.rho) * np.cos(a) + self.flat * np.sin(a)
        if not self.trough:
            return z
        zt = self.rt - (self.w - 0.5 * self.t) * np.sin(a) + self.z_shift
        return np.where(a > self.th_c, zt, z)

    def anchor_offset(self, th: Array) -> Array:
        """Foot centre x minus its anchor x for pitch th (tipping onto a rounded corner, then
        rolling on it; beyond th_c rolling on the face edge up the trough's sides). Its
        derivative is minus the lever, the centre's height above the pitching axis."""
        sg = np.sign(th)
        a = np.abs(th)
        off = -self.rho * a - (self.r - self.rho) * np.sin(a) + self.flat * (np.cos(a) - 1)
        if self.trough:
            # (a foot tipped past its face, a > 3 rad, is outside the model: kept finite)
            at = np.clip(a, self.th_c, 3.0)
            prim = self.w * (np.log(np.tan(0.5 * at)) + np.cos(at)) - 0.5 * self.t * np.cos(at)
            off = np.where(a > self.th_c, self.off_c - (prim - self.prim_c), off)
        return sg * off

    def wedge(self, th: Array) -> Array:
        """Friction per unit weight carried, relative to a flat floor: on the trough's sides
        the contact normals lean by beta (cos beta = w/(Rt |sin th|)), so the normal forces
        that carry the weight are 1/cos beta larger, and so is their friction [C]."""
        if not self.trough:
            return np.ones_like(th)
        return np.maximum(self.rt * np.abs(np.sin(th)) / self.w, 1.0)

    def contact_offset(self, th: Array) -> Array:
        """Foot centre x minus its contact point x (beyond th_c: the face-edge points)."""
        sg = np.sign(th)
        a = np.abs(th)
        off = -(self.r - self.rho) * np.sin(a) + self.flat * np.cos(a)
        if self.trough:
            off = np.where(a > self.th_c, -(self.w - 0.5 * self.t) * np.cos(a), off)
        return sg * off

    def shape(self, th1: Array, th2: Array) -> Shape:
        c1, s1, c2, s2 = np.cos(th1), np.sin(th1), np.cos(th2), np.sin(th2)
        z1 = self.centre_z(th1)
        z2 = self.centre_z(th2)
        cl, sz = self.clamp, self.strip_z
        # strip ends: rear centre + c·u1 + z_s·n1, front centre - c·u2 + z_s·n2, with the axis
        # u = (cos th, sin th) and the foot's up-normal n = (-sin th, cos th)
        end1_z = z1 + cl * s1 + sz * c1
        end2_z = z2 - cl * s2 + sz * c2
        rise = end2_z - end1_z
        # the chord slope psi is small: one pass from the chord at psi = 0
        q = np.sqrt(self.q_arch * (th1 - th2) ** 2 + self.q_s * (th1 + th2) ** 2) + 1e-12
        psi = np.arcsin(np.clip(rise * q / (self.lb * np.sin(q)), -1.0, 1.0))
        b1, b2 = th1 - psi, th2 - psi
        q = np.sqrt(self.q_arch * (b1 - b2) ** 2 + self.q_s * (b1 + b2) ** 2) + 1e-12
        chord = self.lb * np.sin(q) / q
        dx = chord * np.cos(psi) + cl * (c1 + c2) + sz * (s2 - s1)
        lz = self.low_z
        low1_z, low2_z = z1 + cl * s1 + lz * c1, z2 - cl * s2 + lz * c2
        return Shape(z1, z2, dx, b1, b2, chord, end1_z, end2_z, low1_z, low2_z)

    def anchor_separation(self, th1: Array, th2: Array) -> Array:
        return self.shape(th1, th2).dx + self.anchor_offset(th1) - self.anchor_offset(th2)

    def penetration(self, sh: Shape) -> tuple[Array, Array, Array]:
        """How far the rear clamp, the front clamp and a sagging strip's middle would dip
        below the floor (m, >= 0). The strip's middle sags below its chord like an arc with
        the mean end slope."""
        p1 = np.maximum(self.clamp_floor_z - sh.low1_z, 0.0)
        p2 = np.maximum(self.clamp_floor_z - sh.low2_z, 0.0)
        a = 0.5 * (sh.b1 - sh.b2)
        aa = np.maximum(-a, 1e-9)
        sag = np.where(a < 0, sh.chord * (1.0 - np.cos(aa)) / (2.0 * aa), 0.0)
        mid = np.maximum(sag + self.strip_floor_z - 0.5 * (sh.end1_z + sh.end2_z), 0.0)
        return p1, p2, mid


class GaitModel:
    def __init__(self, params: SimParams = DEFAULT, *, medium: str | None = None) -> None:
        """medium "paper" (the paper's simulation: no water drag, no tether) or "rig" (the
        experiment: water drag on both feet and the tether's drag on the rear foot);
        default params.model3d.medium, as the 3D model."""
        self.p = params
        self.medium = medium or params.model3d.medium
        if self.medium not in ("paper", "rig"):
            raise ValueError(f"medium {self.medium!r}: use 'paper' or 'rig'")
        fr = params.friction
        rig = self.medium == "rig"
        water = fr.water_drag_n_s_m if rig else 0.0
        tether = fr.tether_drag_n_s_m if rig else 0.0
        self.drag_rear_n_s_m = fr.viscous_n_s_m + water + tether
        self.drag_front_n_s_m = fr.viscous_n_s_m + water
        # what slides with a foot: the ring, its clamp, half the strip [C]
        m3 = params.model3d
        clamp = m3.clamp_density_kg_m3 * m3.clamp_length_m * m3.clamp_width_m * m3.clamp_height_m
        strip = m3.strip_density_kg_m3 * params.body.length_m * m3.strip_width_m
        strip *= m3.strip_thickness_m
        self.slide_mass_kg = params.foot.mass_kg + clamp + 0.5 * strip
        # a foot's pitch inertia about its own centre: the ring about a diameter and its
        # clamp, a box whose centre is t/2 + clamp_length/2 out along the axis [C]
        arm = 0.5 * params.foot.thickness_m + 0.5 * m3.clamp_length_m
        box = (m3.clamp_length_m**2 + m3.clamp_height_m**2) / 12.0
        clamp_i = clamp * (arm**2 + m3.strip_z_m**2 + box)
        self.pitch_inertia_cm_kg_m2 = params.foot.pitch_inertia_cm_kg_m2 + clamp_i
        self.geo = Geometry(params)
        self.m = params.foot.moment_am2
        self.w = params.foot.weight_n
        self.ei = params.body.ei_n_m2
        self.k_floor = params.body.floor_stiffness_n_m_rad / (params.body.length_m / 4.0) ** 2

    # ------------------------------------------------------------- energy --
    def energy(
        self,
        th1: Array,
        th2: Array,
        x: Array,
        m_a: Array,
        r_a: Array,
        moment: Array,
        sh: Shape | None = None,
    ) -> Array:
        """Potential energy (J); th1, th2, x, moment broadcast together, m_a/r_a end in a
        3-vector. moment is the IPMC's M = m0·V: equal and opposite end moments on the strip
        (the paper's Fig. 3b), > 0 arches it. sh: geo.shape(th1, th2), if already computed."""
        g = self.geo
        if sh is None:
            sh = g.shape(th1, th2)
        b1, b2 = sh.b1, sh.b2
        a, e = b1 - b2, b1 + b2  # twice the arch and the S end slopes
        u = self.ei / g.lb * (g.k_arch * a * a + g.k_s * e * e) + moment * (b2 - b1)
        u = u + self.w * (sh.z1 + sh.z2)
        # foot-foot: K m²/D³ [3 cos(th1 - phi) cos(th2 - phi) - cos(th1 - th2)], phi = slope
        # of the centre-to-centre line (antiparallel moments)
        dz = sh.z2 - sh.z1
        d2 = sh.dx * sh.dx + dz * dz
        dd = np.sqrt(d2)
        ex, ez = sh.dx / dd, dz / dd
        c1, s1, c2, s2 = np.cos(th1), np.sin(th1), np.cos(th2), np.sin(th2)
        p1 = c1 * ex + s1 * ez
        p2 = c2 * ex + s2 * ez
        u = u + _K * self.m**2 / (d2 * dd) * (3.0 * p1 * p2 - (c1 * c2 + s1 * s2))
        pol = float(self.p.rear_foot_polarity) * self.m
        # rear foot m1 = pol (c1, 0, s1), front foot m2 = -pol (c2, 0, s2)
        u = u + _mag_energy(x - 0.5 * sh.dx, sh.z1, pol * c1, pol * s1, m_a, r_a)
        u = u + _mag_energy(x + 0.5 * sh.dx, sh.z2, -pol * c2, -pol * s2, m_a, r_a)
        p1, p2, mid = g.penetration(sh)
        # a foot tipped onto its face: a stiff wall beyond _PITCH_LIMIT_RAD (numerical guard)
        w1 = np.maximum(np.abs(th1) - _PITCH_LIMIT_RAD, 0.0)
        w2 = np.maximum(np.abs(th2) - _PITCH_LIMIT_RAD, 0.0)
        u = u + 0.5 * _WALL_N_M_PER_RAD * (w1 * w1 + w2 * w2)
        return u + 0.5 * self.k_floor * (p1 * p1 + p2 * p2 + mid * mid)

    def _newton(
        self,
        th: Array,
        x: Array,
        m_a: Array,
        r_a: Array,
        moment: Array,
        iters: int,
        inertia: tuple[Array, float] | None = None,
        hold: tuple[Array, Array, Array] | None = None,
    ) -> Array:
        """Damped Newton steps on (th1, th2) from th (n, 2): gradient and Hessian from a 3 x 3
        stencil; an indefinite Hessian is shifted to positive definite (descent), and each
        step is cut to the trust radius.

        inertia = (th_pred, I/dt²): minimise U + I/(2dt²)·|th - th_pred|² instead, the
        implicit-Euler step of the feet's pitch dynamics (th_pred = th + dt·omega)."""
        h = FD_RAD
        offs = PITCH_STENCIL * h
        xs, ms, rs, mos = x[:, None], m_a[:, None, :], r_a[:, None, :], moment[:, None]
        for _ in range(iters):
            e = self.energy(
                th[:, 0:1] + offs[None, :, 0], th[:, 1:2] + offs[None, :, 1], xs, ms, rs, mos
            )
            g1 = (e[:, 1] - e[:, 2]) / (2 * h)
            g2 = (e[:, 3] - e[:, 4]) / (2 * h)
            h11 = (e[:, 1] - 2 * e[:, 0] + e[:, 2]) / (h * h)
            h22 = (e[:, 3] - 2 * e[:, 0] + e[:, 4]) / (h * h)
            h12 = (e[:, 5] - e[:, 6] - e[:, 7] + e[:, 8]) / (4 * h * h)
            if inertia is not None:
                pred, i_dt2 = inertia
                g1 = g1 + i_dt2 * (th[:, 0] - pred[:, 0])
                g2 = g2 + i_dt2 * (th[:, 1] - pred[:, 1])
                h11 = h11 + i_dt2
                h22 = h22 + i_dt2
            half_tr = 0.5 * (h11 + h22)
            lam_min = half_tr - np.sqrt((0.5 * (h11 - h22)) ** 2 + h12 * h12)
            scale = np.abs(half_tr) + 1e-12
            shift = np.where(lam_min > 1e-3 * scale, 0.0, 1e-2 * scale - lam_min)
            a11, a22 = h11 + shift, h22 + shift
            det = a11 * a22 - h12 * h12
            if hold is not None:
                # friction resists the shape change: the step is the quadratic model's
                # minimum with the anchor separation S held (multiplier nu, N) if the weaker
                # anchor's static friction can supply nu, else with its kinetic friction
                # opposing the change
                s_prev, f_static, f_kinetic = hold
                t1, t2 = th[:, 0], th[:, 1]
                sep = self.geo.anchor_separation
                s0 = sep(t1, t2)
                gs1 = (sep(t1 + h, t2) - sep(t1 - h, t2)) / (2 * h)
                gs2 = (sep(t1, t2 + h) - sep(t1, t2 - h)) / (2 * h)
                ag1 = (a22 * g1 - h12 * g2) / det  # A^-1 g
                ag2 = (a11 * g2 - h12 * g1) / det
                as1 = (a22 * gs1 - h12 * gs2) / det  # A^-1 gs
                as2 = (a11 * gs2 - h12 * gs1) / det
                nu = (s_prev - s0 + gs1 * ag1 + gs2 * ag2) / np.maximum(
                    gs1 * as1 + gs2 * as2, 1e-30
                )
                nu = np.where(np.abs(nu) <= f_static, nu, np.sign(nu) * f_kinetic)
                g1 = g1 - nu * gs1
                g2 = g2 - nu * gs2
            d1 = -(a22 * g1 - h12 * g2) / det
            d2 = -(a11 * g2 - h12 * g1) / det
            norm = np.sqrt(d1 * d1 + d2 * d2)
            cut = np.minimum(1.0, _MAX_STEP_RAD / np.maximum(norm, 1e-15))
            th = th + np.stack([d1 * cut, d2 * cut], axis=1)
        return th

    # -------------------------------------------------------------- loads --
    def normal_forces(
        self,
        th: Array,
        x: Array,
        m_a: Array,
        r_a: Array,
        sh: Shape | None = None,
        accel: tuple[Array, ...] | None = None,
    ) -> tuple[Array, Array, Array, Array]:
        """(N_rear, N_front, N_body, F_x): floor reactions and the actuator's pull along x.
        accel: the feet's accelerations (x1'', z1'', th1'', x2'', z2'', th2''), whose
        inertial forces and couples join the balance (d'Alembert); None: quasi-static."""
        g = self.geo
        th1, th2 = th[:, 0], th[:, 1]
        if sh is None:
            sh = g.shape(th1, th2)
        pol = float(self.p.rear_foot_polarity) * self.m
        c1, s1, c2, s2 = np.cos(th1), np.sin(th1), np.cos(th2), np.sin(th2)
        x1, x2 = x - 0.5 * sh.dx, x + 0.5 * sh.dx
        f1x, f1z, t1 = _mag_loads(x1, sh.z1, pol * c1, pol * s1, m_a, r_a)
        f2x, f2z, t2 = _mag_loads(x2, sh.z2, -pol * c2, -pol * s2, m_a, r_a)
        if accel is not None:
            m, i_cm = self.slide_mass_kg, self.pitch_inertia_cm_kg_m2
            f1x, f1z, t1 = f1x - m * accel[0], f1z - m * accel[1], t1 - i_cm * accel[2]
            f2x, f2z, t2 = f2x - m * accel[3], f2z - m * accel[4], t2 - i_cm * accel[5]
        c1x = x1 - g.contact_offset(th1)
        c2x = x2 - g.contact_offset(th2)
        span = np.maximum(c2x - c1x, 1e-4)
        p1, p2, mid = g.penetration(sh)
        k = self.k_floor
        # the clamp ends press on the floor where they are (they belong to their foot's rigid
        # body, so their reaction is added to that foot's); the strip's middle at x
        e1x = x1 + g.clamp * c1 - g.low_z * s1
        e2x = x2 - g.clamp * c2 - g.low_z * s2
        # moments about the rear contact, y component: (r x F)_y = r_z F_x - r_x F_z
        m_rest = sh.z1 * f1x + sh.z2 * f2x - (x1 - c1x) * (f1z - self.w)
        m_rest = m_rest - (x2 - c1x) * (f2z - self.w) + t1 + t2
        m_rest = m_rest - k * (p1 * (e1x - c1x) + p2 * (e2x - c1x) + mid * (x - c1x))
        n2 = m_rest / span
        n1 = 2 * self.w - f1z - f2z - k * (p1 + p2 + mid) - n2
        return n1 + k * p1, n2 + k * p2, k * mid, f1x + f2x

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
        v1: Array,
        v2: Array,
        roll: Array,
    ) -> tuple[Array, Array]:
        """Slides (d1, d2) of the two anchors in one step, d2 - d1 = ds, from Coulomb
        friction per foot, the medium's linear drag on each foot and each foot's inertia
        (m, sliding at v1, v2 in the last step): a foot can anchor only if its static
        friction holds the actuator's pull, the other foot's kinetic friction and drag, and
        the force that accelerates the other foot (and stops this one)."""
        n1 = np.maximum(n1, 0.0)
        n2 = np.maximum(n2, 0.0)
        nb = np.maximum(nb, 0.0)
        m_dt2 = self.slide_mass_kg / dt**2
        cv1 = self.drag_rear_n_s_m / dt + m_dt2
        cv2 = self.drag_front_n_s_m / dt + m_dt2
        # momentum carried into the step (v1, v2: the feet's centre velocities, slide and
        # rolling); the feet's centres also move by rolling this step (roll, the two feet's
        # rolling displacements summed): that acceleration too needs the floor's friction
        fx = fx + self.slide_mass_kg * (v1 + v2) / dt - self.slide_mass_kg * roll / dt**2
        k1, k2 = muk[:, 0] * n1, muk[:, 1] * n2
        kb = 0.5 * (muk[:, 0] + muk[:, 1]) * nb
        sds = np.sign(ds)
        # A: rear anchored, front slides ds.  B: front anchored, rear slides -ds.
        react_a = fx - k2 * sds - cv2 * ds - kb * sds
        react_b = fx + k1 * sds + cv1 * ds + kb * sds
        ok_a = np.abs(react_a) <= mus[:, 0] * n1
        ok_b = np.abs(react_b) <= mus[:, 1] * n2
        pick_a = ok_a & (~ok_b | (k2 <= k1))
        pick_b = ok_b & ~pick_a
        d1 = np.where(pick_b, -ds, 0.0)
        both = ~(pick_a | pick_b)
        if np.any(both):
            d1 = d1.copy()
            d1[both] = self._both_slide(ds[both], fx[both], k1[both], k2[both], kb[both], cv1, cv2)
        return d1, d1 + ds

    @staticmethod
    def _both_slide(
        ds: Array, fx: Array, k1: Array, k2: Array, kb: Array, cv1: float, cv2: float
    ) -> Array:
        """Root of h(d) = fx - k1 s(d) - k2 s(d+ds) - kb s(d+ds/2) - cv1 d - cv2 (d+ds),
        s = sign.

        h falls monotonically with jumps at the breakpoints 0, -ds, -ds/2: the root is either
        inside a piece (linear there) or at a breakpoint that h jumps across.
        """
        bps = np.sort(np.stack([np.zeros_like(ds), -ds, -0.5 * ds], axis=1), axis=1)
        cvs = cv1 + cv2

        def h(d: Array, eps: float) -> Array:
            e = d + eps
            return (
                fx
                - k1 * np.sign(e)
                - k2 * np.sign(e + ds)
                - kb * np.sign(e + 0.5 * ds)
                - cv1 * d
                - cv2 * (d + ds)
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
            d = (fx - s_sum - cv2 * ds) / cvs
            ok = np.isnan(out) & (d > lo) & (d < hi)
            out = np.where(ok, d, out)
        for j in range(3):
            b = bps[:, j]
            ok = np.isnan(out) & (h(b, -1e-15) >= 0) & (h(b, 1e-15) <= 0)
            out = np.where(ok, b, out)
        return np.where(np.isnan(out), 0.0, out)

    # ---------------------------------------------------------------- run --
    def settle(self, th: Array, x: Array, m_a: Array, r_a: Array, moment: Array) -> Array:
        """The shape the robot takes when put down flat: Newton descent from th."""
        return self._newton(th, x, m_a, r_a, moment, _START_ITERS)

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
        offset) and the IPMC moment. The run stops early once every trial is past stop_x_mm
        (the coupled stepper stops stepping each trial once it is past, holding its state).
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
        geo = self.geo
        if p.foot_dynamics not in ("coupled", "rolling"):
            raise ValueError(f"foot_dynamics {p.foot_dynamics!r}: use 'coupled' or 'rolling'")
        if p.normal_forces not in ("quasi_static", "dynamic"):
            raise ValueError(f"normal_forces {p.normal_forces!r}: use 'quasi_static' or 'dynamic'")
        iters = p.newton_iters
        # pitch inertia of a foot about its floor contact; the body's losses damp the pitch
        # velocity carried into the next step (implicit Euler on th'' = -dU/dth / I)
        i_dt2 = p.foot.pitch_inertia_kg_m2 / dt**2
        damp = 1.0 / (1.0 + p.foot.pitch_damping_n_m_s / (p.foot.pitch_inertia_kg_m2 / dt))

        outs = {k: np.full((n, steps), np.nan) for k in ("x", "t1", "t2", "x1", "x2", "n1", "n2")}

        def actuator(k: int) -> tuple[Array, Array]:
            ang = magnet_angle_rad[:, k]
            pos = trials.position_m
            if trials.jitter_angle_rad > 0:
                ang = ang + rng.normal(0.0, trials.jitter_angle_rad, n)
                pos = pos + rng.normal(0.0, trials.jitter_pos_m, (n, 3))
            m_a = p.actuator.moment_am2 * dipole_direction(ang, trials.tilt_rad)
            return m_a, pos

        if p.foot_dynamics == "coupled":

            def record(
                k: int, rows: npt.NDArray[np.intp], th: Array, x: Array, n1: Array, n2: Array
            ) -> None:
                for key, val in (("x", x), ("t1", th[:, 0]), ("t2", th[:, 1]), ("n1", n1)):
                    outs[key][rows, k] = val
                outs["n2"][rows, k] = n2

            last = run_coupled(
                self, t_s, magnet_angle_rad, moment_n_m, trials, start_x_m, rng, mus,
                stop_x_mm, on_step, actuator, record,
            )  # fmt: skip
            # a robot past stop_x_mm was no longer stepped: it holds its last state
            for val in outs.values():
                done = np.isnan(val[:, :last])
                src = np.where(done, 0, np.arange(last)[None, :])
                np.maximum.accumulate(src, axis=1, out=src)
                val[:, :last] = np.take_along_axis(val[:, :last], src, axis=1)
            dx = geo.shape(outs["t1"][:, :last], outs["t2"][:, :last]).dx
            outs["x1"][:, :last] = outs["x"][:, :last] - 0.5 * dx
            outs["x2"][:, :last] = outs["x"][:, :last] + 0.5 * dx
            return self._result(t_s, outs, last)

        x = np.asarray(start_x_m, dtype=float).copy()
        m_a, r_a = actuator(0)
        th = self.settle(np.zeros((n, 2)), x, m_a, r_a, moment_n_m[:, 0])
        th_prev = th.copy()
        a1 = x - 0.5 * geo.shape(th[:, 0], th[:, 1]).dx - geo.anchor_offset(th[:, 0])
        s_prev = geo.anchor_separation(th[:, 0], th[:, 1])
        a2 = a1 + s_prev
        v1, v2 = np.zeros(n), np.zeros(n)
        o1, o2 = geo.anchor_offset(th[:, 0]), geo.anchor_offset(th[:, 1])
        n1, n2 = np.full(n, self.w), np.full(n, self.w)  # replaced by the loads at step 0
        last = steps
        for k in range(steps):
            if k > 0:
                m_a, r_a = actuator(k)
                pred = th + (th - th_prev) * damp
                th_prev = th
                hold = None
                if p.shape_friction:
                    kw = np.stack([geo.wedge(th[:, 0]), geo.wedge(th[:, 1])], axis=1)
                    mus_k, muk_k = mus * kw, muk * kw
                    weak = mus_k[:, 0] * np.maximum(n1, 0.0) <= mus_k[:, 1] * np.maximum(n2, 0.0)
                    f_s = np.where(weak, mus_k[:, 0] * n1, mus_k[:, 1] * n2).clip(min=0.0)
                    f_k = np.where(weak, muk_k[:, 0] * n1, muk_k[:, 1] * n2).clip(min=0.0)
                    hold = (s_prev, f_s, f_k)
                th = self._newton(pred, x, m_a, r_a, moment_n_m[:, k], iters, (pred, i_dt2), hold)
            t1, t2 = th[:, 0], th[:, 1]
            sh = geo.shape(t1, t2)
            o1_new, o2_new = geo.anchor_offset(t1), geo.anchor_offset(t2)
            s_new = sh.dx + o1_new - o2_new
            n1, n2, nb, fx = self.normal_forces(th, x, m_a, r_a, sh)
            do1, do2 = o1_new - o1, o2_new - o2
            o1, o2 = o1_new, o2_new
            kw = np.stack([geo.wedge(t1), geo.wedge(t2)], axis=1)
            d1, d2 = self._slide(
                s_new - s_prev, fx, n1, n2, nb, mus * kw, muk * kw, dt, v1, v2, do1 + do2
            )
            # each foot's centre velocity: its anchor's slide plus its rolling
            v1, v2 = (d1 + do1) / dt, (d2 + do2) / dt
            a1 += d1
            a2 += d2
            s_prev = s_new
            x1 = a1 + o1
            x2 = a2 + o2
            x = 0.5 * (x1 + x2)
            for key, val in (("x", x), ("t1", t1), ("t2", t2), ("x1", x1), ("x2", x2)):
                outs[key][:, k] = val
            outs["n1"][:, k] = n1
            outs["n2"][:, k] = n2
            if k % 50 == 0:
                if on_step is not None:
                    on_step(k)
                if stop_x_mm is not None and np.all(x * 1e3 > stop_x_mm):
                    last = k + 1
                    break
        return self._result(t_s, outs, last)

    @staticmethod
    def _result(t_s: Array, outs: dict[str, Array], last: int) -> GaitResult:
        n = outs["x"].shape[0]
        sl = slice(0, last)
        o = {k: v[:, sl] for k, v in outs.items()}
        return GaitResult(
            t_s=np.asarray(t_s[sl]),
            x_mm=o["x"] * 1e3,
            alpha_rad=0.5 * (o["t1"] - o["t2"]),
            pitch_rear_rad=o["t1"],
            pitch_front_rad=o["t2"],
            x_rear_mm=o["x1"] * 1e3,
            x_front_mm=o["x2"] * 1e3,
            n_rear_n=o["n1"],
            n_front_n=o["n2"],
            reached_s=np.full(n, float(t_s[last - 1])),
        )
