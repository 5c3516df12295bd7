"""The 3D model's stepping loop: every trial of a batch in one persistent mujoco.Batch.

Each step (dt = Model3dParams.dt_s): read every simulation's foot poses, compute in numpy,
vectorised across the batch, the force (Eq. 2) and torque (Eq. 3) on each foot from the
actuation dipole and from the other foot (magnetics.py), write them to xfrc_applied at the
magnet centres (the feet's centres of mass), write the IPMC moment M = m0 V to every hinge
(qfrc_applied: a uniform moment on the strip is the same torque at each joint, and the same
as the paper's equal and opposite end torques; a test checks the two agree), add the
tether's drag in the rig medium, and step all simulations on the machine's threads. Python
callbacks are not used: mujoco.Batch refuses them, and they would take the GIL every step.

`import mujoco` happens here only; the reduced model never imports this module.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .magnet import MagnetTrials, dipole_direction
from .magnetics import dipole_field, dipole_force
from .mujoco_model import foot_spacing_m, mjcf
from .params import DEFAULT, SimParams

# MuJoCo picks its OpenGL back end when it is first imported: headless EGL unless told
# otherwise, so that a later render in the same process works (render.py).
os.environ.setdefault("MUJOCO_GL", "egl")

Array = npt.NDArray[np.float64]
SETTLE_S = 0.3  # the robot settles under the t = 0 loads before the clock starts
RECORD_EVERY_S = 0.01  # trajectory sampling (the metrics interpolate between samples)


@dataclass(frozen=True)
class Gait3dResult:
    """GaitResult's fields (so metrics and experiments take either model) plus the 3D pose."""

    t_s: Array  # (steps,)
    x_mm: Array  # (n, steps) robot position (mean of the foot centres)
    alpha_rad: Array  # (n, steps) (elevation of the rear foot - that of the front) / 2
    n_rear_n: Array  # (n, steps) the trough's vertical reaction on each foot, N (run's
    n_front_n: Array  # contact_forces=True; NaN otherwise)
    reached_s: Array  # (n,)
    unstable: npt.NDArray[np.bool_]  # (n,) trials MuJoCo had to reset (their rows are NaN)
    pitch_rear_rad: Array  # (n, steps) elevation of each foot's axis (+ = its +x end up)
    pitch_front_rad: Array
    x_rear_mm: Array  # (n, steps) foot centres
    x_front_mm: Array
    z_rear_mm: Array
    z_front_mm: Array
    qpos: Array | None = None  # (n, frames, nq) every qpos_every_s, if asked (for rendering)
    qvel: Array | None = None  # (n, frames, nv) with qpos
    qpos_t_s: Array | None = None


def load_model(p: SimParams = DEFAULT, **kw: object) -> object:
    import mujoco

    return mujoco.MjModel.from_xml_string(mjcf(p, **kw))  # type: ignore[arg-type]


def threads() -> int:
    env = os.environ.get("MEESO_SIM_THREADS")
    return int(env) if env else max(os.cpu_count() or 1, 1)


def feet_dipoles(
    xpos: Array, xmat: Array, b_rear: int, b_front: int, rear_moment_am2: float
) -> tuple[Array, Array]:
    """Foot centres (n, 2, 3) and dipoles (n, 2, 3), rear first: each along its body's x axis
    (the ring's axis), the front one of opposite polarity."""
    pos = np.stack([xpos[:, b_rear], xpos[:, b_front]], axis=1)
    axes = np.stack([xmat[:, b_rear, 0::3], xmat[:, b_front, 0::3]], axis=1)  # column 0
    return pos, axes * np.array([rear_moment_am2, -rear_moment_am2])[None, :, None]


def foot_loads(pos: Array, m_feet: Array, m_a: Array, r_a: Array) -> tuple[Array, Array]:
    """Force (Eq. 2) and torque about its centre (Eq. 3) on each foot, (n, 2, 3) each, from
    the actuator dipole m_a at r_a (n, 3) and from the other foot."""
    m_a, r_a = m_a[:, None, :], r_a[:, None, :]
    other_m, other_p = m_feet[:, ::-1], pos[:, ::-1]
    force = dipole_force(m_a, r_a, m_feet, pos) + dipole_force(other_m, other_p, m_feet, pos)
    field = dipole_field(m_a, r_a, pos) + dipole_field(other_m, other_p, pos)
    return force, np.cross(m_feet, field)


class _Reactions:
    """The trough's vertical reaction on each foot, read off every simulation of a batch:
    its state copied out, a forward pass for the contact forces at that state (the loads are
    the last step's), and each contact's force on the foot's ring taken to the world frame."""

    def __init__(self, batch: Any, g_rear: int, g_front: int) -> None:
        import mujoco

        self.batch = batch
        # one model per simulation: the feet's friction differs per trial
        self.models = [batch.get_model(i) for i in range(batch.nsim)]
        self.data = mujoco.MjData(self.models[0])
        self.geoms = (g_rear, g_front)
        self.f6 = np.zeros(6)

    def vertical_n(self) -> tuple[Array, Array]:
        import mujoco

        out = np.zeros((2, len(self.models)))
        d, f6 = self.data, self.f6
        for i, m in enumerate(self.models):
            self.batch.get_data(i, d)
            mujoco.mj_forward(m, d)
            for c in range(d.ncon):
                con = d.contact[c]
                for k, g in enumerate(self.geoms):
                    if g in (con.geom1, con.geom2):
                        mujoco.mj_contactForce(m, d, c, f6)
                        # f6[:3]: geom1's push on geom2 in the contact frame (rows: the
                        # normal, two tangents); the foot may be either geom
                        world = con.frame.reshape(3, 3).T @ f6[:3]
                        out[k, i] += world[2] if con.geom2 == g else -world[2]
        return out[0], out[1]


class Mujoco3dModel:
    """Same `run` as gait.GaitModel; t_s is the physics step grid (dt = model3d.dt_s)."""

    def __init__(self, params: SimParams = DEFAULT, *, medium: str | None = None) -> None:
        self.p = params
        self.medium = medium or params.model3d.medium
        self.model = load_model(params, medium=self.medium)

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
        actuator_on: bool = True,
        qpos_every_s: float | None = None,
        contact_forces: bool = False,
    ) -> Gait3dResult:
        """contact_forces: also record the trough's vertical reaction on each foot (the
        z-component of its contacts' forces, as the reduced model's n_rear_n / n_front_n);
        off by default, since it costs a forward pass per trial per sample."""
        import mujoco
        from mujoco.batch import Batch

        p = self.p
        m3 = p.model3d
        model = self.model
        n, steps = magnet_angle_rad.shape
        dt = float(model.opt.timestep)  # type: ignore[attr-defined]
        if steps > 1 and abs((t_s[1] - t_s[0]) - dt) > 1e-9:
            raise ValueError(f"t_s step {t_s[1] - t_s[0]:g} s must equal the 3D dt {dt:g} s")

        def bid(name: str) -> int:
            return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name))

        def gid(name: str) -> int:
            return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name))

        b_r, b_f = bid("foot_rear"), bid("foot_front")
        hinge_dofs = np.array(
            [
                model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"bend{i}")]  # type: ignore[attr-defined]
                for i in range(1, m3.n_segments)
            ]
        )
        batch = Batch(model, n, threads(), persistent=True)
        qpos, qvel = batch.bind("qpos"), batch.bind("qvel")
        xpos, xmat = batch.bind("xpos"), batch.bind("xmat")
        xfrc, qfrc = batch.bind("xfrc_applied"), batch.bind("qfrc_applied")
        fr = p.friction
        if friction_scatter is None:
            friction_scatter = rng.standard_normal((n, 2))
        scat = np.clip(1.0 + fr.scatter * np.asarray(friction_scatter), 0.5, 1.5)
        gfr = batch.expand("geom_friction")
        gfr[:, gid("foot_rear"), 0] = m3.mu * scat[:, 0]
        gfr[:, gid("foot_front"), 0] = m3.mu * scat[:, 1]
        x0 = np.asarray(start_x_m, dtype=float) - foot_spacing_m(p) / 2
        qpos[:, 0] = x0
        mujoco.mj_forward(model, mujoco.MjData(model))
        batch.forward()

        pol = float(p.rear_foot_polarity) * p.foot.moment_am2
        m_act = p.actuator.moment_am2 if actuator_on else 0.0
        c_tether = m3.tether_drag_n_s_m if self.medium == "rig" else 0.0
        jit_a, jit_p = trials.jitter_angle_rad, trials.jitter_pos_m

        def apply_loads(k: int) -> None:
            pos, m_feet = feet_dipoles(xpos, xmat, b_r, b_f, pol)
            ang = magnet_angle_rad[:, k]
            r_a = trials.position_m
            if jit_a > 0:
                ang = ang + rng.normal(0.0, jit_a, n)
                r_a = r_a + rng.normal(0.0, jit_p, (n, 3))
            m_a = m_act * dipole_direction(ang, trials.tilt_rad)
            force, torque = foot_loads(pos, m_feet, m_a, np.asarray(r_a))
            xfrc[:, b_r, :3] = force[:, 0]
            xfrc[:, b_r, 3:] = torque[:, 0]
            xfrc[:, b_f, :3] = force[:, 1]
            xfrc[:, b_f, 3:] = torque[:, 1]
            if c_tether > 0:
                xfrc[:, b_r, 0] -= c_tether * qvel[:, 0]
            qfrc[:, hinge_dofs] = moment_n_m[:, k][:, None]

        vel = mujoco.mjtStage.mjSTAGE_VEL
        for _ in range(round(SETTLE_S / dt)):
            apply_loads(0)
            batch.step(stage=vel)

        every = max(round(RECORD_EVERY_S / dt), 1)
        rec = list(range(0, steps, every))
        cols = {
            k: np.full((n, len(rec)), np.nan)
            for k in ("x", "xr", "xf", "zr", "zf", "pr", "pf", "nr", "nf")
        }
        reactions = (
            _Reactions(batch, gid("foot_rear"), gid("foot_front")) if contact_forces else None
        )
        last = len(rec)
        j = 0
        q_every = max(round(qpos_every_s / dt), 1) if qpos_every_s else 0
        q_rows: list[Array] = []
        v_rows: list[Array] = []
        q_t: list[float] = []
        for k in range(steps):
            if q_every and k % q_every == 0:
                q_rows.append(qpos.copy())
                v_rows.append(qvel.copy())
                q_t.append(float(t_s[k]))
            if k % every == 0:
                xr, xf = xpos[:, b_r], xpos[:, b_f]
                cols["xr"][:, j] = xr[:, 0] * 1e3
                cols["xf"][:, j] = xf[:, 0] * 1e3
                cols["zr"][:, j] = xr[:, 2] * 1e3
                cols["zf"][:, j] = xf[:, 2] * 1e3
                cols["x"][:, j] = 0.5 * (xr[:, 0] + xf[:, 0]) * 1e3
                cols["pr"][:, j] = np.arctan2(xmat[:, b_r, 6], xmat[:, b_r, 0])
                cols["pf"][:, j] = np.arctan2(xmat[:, b_f, 6], xmat[:, b_f, 0])
                if reactions is not None:
                    cols["nr"][:, j], cols["nf"][:, j] = reactions.vertical_n()
                j += 1
                if j % 5 == 0:
                    if on_step is not None:
                        on_step(k)
                    if stop_x_mm is not None and np.all(cols["x"][:, j - 1] > stop_x_mm):
                        last = j
                        break
            apply_loads(k)
            batch.step(stage=vel)
        sl = slice(0, last)
        t_rec = np.asarray(t_s)[rec][sl]
        # MuJoCo resets a simulation whose accelerations blow up (mjWARN_BADQACC): such a
        # trial's trajectory is not physics any more, so it is dropped (NaN), and said.
        bad = np.asarray(batch.warning)[:, int(mujoco.mjtWarning.mjWARN_BADQACC), 1] > 0
        if np.any(bad):
            print(
                f"3D model: {int(bad.sum())} of {n} trials went numerically unstable and are "
                "left out (NaN)",
                file=sys.stderr,
            )
            for c in cols.values():
                c[bad] = np.nan
        return Gait3dResult(
            t_s=t_rec,
            x_mm=cols["x"][:, sl],
            alpha_rad=0.5 * (cols["pr"][:, sl] - cols["pf"][:, sl]),
            n_rear_n=cols["nr"][:, sl],
            n_front_n=cols["nf"][:, sl],
            reached_s=np.full(n, float(t_rec[-1])),
            unstable=bad,
            pitch_rear_rad=cols["pr"][:, sl],
            pitch_front_rad=cols["pf"][:, sl],
            x_rear_mm=cols["xr"][:, sl],
            x_front_mm=cols["xf"][:, sl],
            z_rear_mm=cols["zr"][:, sl],
            z_front_mm=cols["zf"][:, sl],
            qpos=np.stack(q_rows, axis=1) if q_rows else None,
            qvel=np.stack(v_rows, axis=1) if v_rows else None,
            qpos_t_s=np.array(q_t) if q_rows else None,
        )
