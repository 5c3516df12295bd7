"""Physics checks of the 3D MuJoCo model (issue 8 item 4). Each compares against a closed
form, an independent library (magpylib) or a symmetry, so a wrong sign, spring constant,
joint layout or load would fail here. Runs are short (a few seconds of simulated time)."""

from __future__ import annotations

import dataclasses as dc

import magpylib as mp
import mujoco
import numpy as np
from meeso_sim.batch import run_batch
from meeso_sim.calibration_scan_3d import paired_change
from meeso_sim.controllers import LawSpec
from meeso_sim.magnet import FrequencySchedule, MagnetTrials, draw_trials
from meeso_sim.magnetics import dipole_energy
from meeso_sim.metrics import speed_at_x0
from meeso_sim.mujoco_model import mjcf
from meeso_sim.mujoco_sim import Gait3dResult, Mujoco3dModel, feet_dipoles, foot_loads
from meeso_sim.params import DEFAULT, SimParams


def _id(m: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    return int(mujoco.mj_name2id(m, kind, name))


# ------------------------------------------------------------ the strip (Eq. 9) --
def _cantilever(end_pair: bool, moment_n_m: float) -> tuple[float, float, np.ndarray]:
    """Rear foot welded, no front foot, no gravity or trough: (tip angle, tip deflection,
    hinge angles) at rest under an end moment, applied either as the paper's equal and
    opposite end torques (end_pair) or as the same torque on every hinge."""
    m = mujoco.MjModel.from_xml_string(
        mjcf(DEFAULT, fixed_root=True, front_foot=False, trough=False, gravity=False)
    )
    m.dof_damping[:] = 2e-5  # overdamped: reach the static shape quickly
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    tip = _id(m, mujoco.mjtObj.mjOBJ_SITE, "strip_tip")
    z0 = float(d.site_xpos[tip, 2])
    n = DEFAULT.model3d.n_segments
    last, first = (_id(m, mujoco.mjtObj.mjOBJ_BODY, f"seg{i}") for i in (n, 1))
    for _ in range(3000):
        if end_pair:
            y_last = d.xmat[last].reshape(3, 3)[:, 1]
            d.xfrc_applied[last, 3:] = moment_n_m * y_last
            d.xfrc_applied[first, 3:] = -moment_n_m * d.xmat[first].reshape(3, 3)[:, 1]
        else:
            d.qfrc_applied[:] = moment_n_m
        mujoco.mj_step(m, d)
    assert np.abs(d.qvel).max() < 1e-6, "not at rest"
    x_axis = d.xmat[last].reshape(3, 3)[:, 0]
    return float(np.arctan2(-x_axis[2], x_axis[0])), z0 - float(d.site_xpos[tip, 2]), d.qpos.copy()


def test_clamped_strip_under_an_end_moment_matches_the_beam_formulas() -> None:
    ei, length = DEFAULT.body.ei_n_m2, DEFAULT.body.length_m
    moment = 0.05 * ei / length  # small: tip angle 0.05 rad
    angle, deflection, q_pair = _cantilever(True, moment)
    np.testing.assert_allclose(angle, moment * length / ei, rtol=0.02)
    np.testing.assert_allclose(deflection, moment * length**2 / (2 * ei), rtol=0.02)
    # the same moment distributed over the joints gives the same shape
    _, _, q_joints = _cantilever(False, moment)
    np.testing.assert_allclose(q_joints, q_pair, rtol=1e-3, atol=1e-9)
    assert len(q_pair) == DEFAULT.model3d.n_segments - 1


# ------------------------------------------------------- magnetics vs magpylib --
def test_foot_force_and_torque_at_random_poses_equal_magpylib() -> None:
    p = DEFAULT
    m = mujoco.MjModel.from_xml_string(mjcf(p))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(7)
    b_r = _id(m, mujoco.mjtObj.mjOBJ_BODY, "foot_rear")
    b_f = _id(m, mujoco.mjtObj.mjOBJ_BODY, "foot_front")
    pol = p.rear_foot_polarity * p.foot.moment_am2
    for _ in range(5):
        d.qpos[:3] = rng.normal(0, 0.01, 3)
        quat = rng.normal(size=4)
        d.qpos[3:7] = quat / np.linalg.norm(quat)
        d.qpos[7:] = rng.normal(0, 0.15, m.nq - 7)
        mujoco.mj_kinematics(m, d)
        pos, m_feet = feet_dipoles(d.xpos[None], d.xmat[None], b_r, b_f, pol)
        m_a = rng.normal(0, 20.0, 3)
        r_a = np.array([0.0, 0.0, 0.1]) + rng.normal(0, 0.03, 3)
        force, torque = foot_loads(pos, m_feet, m_a[None], r_a[None])
        for i in (0, 1):
            sources = [
                mp.misc.Dipole(moment=m_a, position=r_a),
                mp.misc.Dipole(moment=m_feet[0, 1 - i], position=pos[0, 1 - i]),
            ]
            target = mp.misc.Dipole(moment=m_feet[0, i], position=pos[0, i])
            f_ref, t_ref = mp.getFT(sources, target, pivot=pos[0, i])
            f_ref, t_ref = np.sum(f_ref, axis=0), np.sum(t_ref, axis=0)
            # the foot's axis is its body x axis (the ring is coaxial with the strip)
            rot = d.xmat[b_r if i == 0 else b_f].reshape(3, 3)
            np.testing.assert_allclose(m_feet[0, i], pol * (1 - 2 * i) * rot[:, 0])
            np.testing.assert_allclose(force[0, i], f_ref, rtol=1e-4, atol=1e-7)
            np.testing.assert_allclose(torque[0, i], t_ref, rtol=1e-4, atol=1e-9)


# ------------------------------------------------------------- gait symmetries --
def _quiet(p: SimParams = DEFAULT) -> SimParams:
    return dc.replace(p, noise=dc.replace(p.noise, position_mm=0.0, angle_deg=0.0))


def _travel_mm(
    params: SimParams, laws: list[LawSpec], *, f_hz: float = 1.0, dur: float = 4.0, trials: int = 2
) -> list[np.ndarray]:
    res = run_batch(
        laws,
        trials,
        "ideal",
        params=params,
        duration_s=dur,
        stop_x_mm=None,
        schedule=FrequencySchedule(f_hz),
        model="3d",
    )
    x = res.gait.x_mm
    return [x[s, -1] - x[s, 0] for s in res.slices]


def test_without_the_actuation_magnet_the_robot_does_not_travel() -> None:
    p = _quiet()
    dead = dc.replace(p, actuator=dc.replace(p.actuator, moment_am2=0.0))
    still, switching = _travel_mm(
        dead, [LawSpec("off"), LawSpec("square", amplitude_v=3.0, phase_deg=0.0)]
    )
    assert np.all(np.abs(still) < 0.05), still
    # the IPMC alone, switching every half turn, cannot walk the robot (paper §3)
    assert np.all(np.abs(switching) < 0.5), switching
    # ...while the same robot with the magnet walks ~5 mm per turn
    (live,) = _travel_mm(p, [LawSpec("off")])
    assert np.all(live > 8.0), live


def test_reversing_the_rotation_reverses_the_travel() -> None:
    p = _quiet()
    (fwd,) = _travel_mm(p, [LawSpec("off")], f_hz=1.0)
    (rev,) = _travel_mm(p, [LawSpec("off")], f_hz=-1.0)
    assert np.all(fwd > 8.0), fwd
    assert np.all(rev < -8.0), rev
    np.testing.assert_allclose(-rev.mean(), fwd.mean(), rtol=0.3)


def _energy_j(m: mujoco.MjModel, d: mujoco.MjData, p: SimParams, r_a: np.ndarray) -> float:
    """Kinetic + springs + weight in water + all three dipoles' interaction energy."""
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mv = np.zeros(m.nv)
    mujoco.mj_mulM(m, d, mv, d.qvel)
    kinetic = 0.5 * float(d.qvel @ mv)
    hinge = m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    q = d.qpos[m.jnt_qposadr[hinge]]
    spring = 0.5 * float(np.sum(m.jnt_stiffness[hinge] * q**2))
    weight = m.body_mass * (1.0 - m.body_gravcomp) * 9.81
    gravity = float(np.sum(weight * d.xipos[:, 2]))
    b_r = _id(m, mujoco.mjtObj.mjOBJ_BODY, "foot_rear")
    b_f = _id(m, mujoco.mjtObj.mjOBJ_BODY, "foot_front")
    pos, mf = feet_dipoles(
        d.xpos[None], d.xmat[None], b_r, b_f, p.rear_foot_polarity * p.foot.moment_am2
    )
    m_a = p.actuator.moment_am2 * np.array([1.0, 0.0, 0.0])  # the magnet held at angle 0
    mag = dipole_energy(m_a, r_a, mf[0], pos[0]).sum()
    mag += dipole_energy(mf[0, 0], pos[0, 0], mf[0, 1], pos[0, 1])
    return kinetic + spring + gravity + float(mag)


def _at_rest(
    p: SimParams, seconds: float, seed: int, start_x_m: list[float], **run_kw: object
) -> tuple[Mujoco3dModel, MagnetTrials, Gait3dResult]:
    """One trial per start position, the magnet standing still, 0 V."""
    model = Mujoco3dModel(p)
    dt = p.model3d.dt_s
    t = np.arange(round(seconds / dt)) * dt
    rng = np.random.default_rng(seed)
    n = len(start_x_m)
    trials = draw_trials(n, rng, p.actuator, p.noise, robot_axis_z_m=p.foot.radius_m)
    angle = np.zeros((n, len(t)))
    res = model.run(t, angle, np.zeros_like(angle), trials, np.array(start_x_m), rng, **run_kw)
    return model, trials, res


def _weight_in_water_n(m: mujoco.MjModel) -> float:
    return float(np.sum(m.body_mass * (1.0 - m.body_gravcomp))) * 9.81


def test_a_still_magnet_and_0v_the_robot_settles_and_its_energy_does_not_grow() -> None:
    p = _quiet()
    model, trials, res = _at_rest(p, 3.0, 1, [-2e-3], qpos_every_s=0.05)
    m = model.model
    d = mujoco.MjData(m)
    assert res.qpos is not None and res.qvel is not None
    energy = []
    for q, v in zip(res.qpos[0], res.qvel[0], strict=True):
        d.qpos[:], d.qvel[:] = q, v
        energy.append(_energy_j(m, d, p, trials.position_m[0]))
    e = np.array(energy)
    # The scale of the slack: what it shed while settling, but at least the energy of lifting
    # the robot's weight in water by 10 µm (when it starts settled, the series is the soft
    # contacts' nJ-level noise, which the energy sum does not include).
    weight_n = _weight_in_water_n(m)
    scale = max(float(np.ptp(e)), weight_n * 10e-6)
    # never above the energy it had before (a little slack for the soft contacts)
    assert np.all(e[1:] <= np.minimum.accumulate(e)[:-1] + 0.02 * scale), np.diff(e)
    # settled: the last second moves the robot by less than a micrometre
    x = res.x_mm[0]
    assert np.ptp(x[res.t_s > 2.0]) < 1e-3, np.ptp(x[res.t_s > 2.0])
    # what is left is the feet rocking on their rims, which only the soft contacts damp in
    # medium paper (no water): a few mrad/s, against ~4.5 rad/s RMS for the walking feet
    v_end = res.qvel[0, -1]
    assert np.abs(v_end[:3]).max() < 1e-4, v_end[:3]  # m/s, the rear foot's centre
    assert np.abs(v_end[3:]).max() < 1e-2, v_end[3:]  # rad/s, its rotation and the hinges


def test_at_rest_the_troughs_reactions_on_the_two_feet_carry_the_robots_weight_in_water() -> None:
    """The recorded reactions (contact_forces=True) against the weight less buoyancy of every
    body: a wrong sign, frame or geom in the contact sum would fail it."""
    model, _, res = _at_rest(
        _quiet(), 1.0, 2, [-2e-3, 1e-3], actuator_on=False, contact_forces=True
    )
    weight_n = _weight_in_water_n(model.model)
    late = res.t_s > 0.5
    total = res.n_rear_n[:, late] + res.n_front_n[:, late]
    np.testing.assert_allclose(total, weight_n, rtol=0.02)
    # the robot is symmetric but for its clamps' sides: each foot carries about half
    share = res.n_rear_n[:, late] / total
    assert np.all((share > 0.4) & (share < 0.6)), share


# ------------------------------------------------------------ time-step choice --
def test_halving_the_time_step_changes_the_speed_at_x0_by_less_than_2_percent() -> None:
    """The gait is irregular from turn to turn (stick-slip), so this is a statistical check on
    the sweeps' metric (mean speed over the three turns after x = 0): the same 24 trials (seed,
    pose errors, start, friction) at dt, dt/2 and dt/8, so the trial-to-trial spread cancels in
    the per-trial differences. Halving dt must change the speed by less than 2 % plus two of
    their standard errors (~1-2 % here), and so must three halvings: a step that passes one
    halving but drifts under the next ones (as MuJoCo's native cylinder collider made the
    model do, docs/simulation.md §8.2) is not converged."""

    def speeds(dt: float) -> np.ndarray:
        p = dc.replace(DEFAULT, model3d=dc.replace(DEFAULT.model3d, dt_s=dt))
        res = run_batch(
            [LawSpec("off")], 24, "ideal", params=p, duration_s=4.5, stop_x_mm=None, model="3d"
        )
        return speed_at_x0(res.gait.t_s, res.gait.x_mm)

    dt = DEFAULT.model3d.dt_s
    coarse = speeds(dt)
    for fine_dt in (dt / 2, dt / 8):
        change, se, n = paired_change(coarse, speeds(fine_dt))
        assert n >= 22  # (almost) every trial crossed x = 0 and ran three turns beyond
        assert abs(change) < 0.02 + 2 * se, (fine_dt, change, se)
